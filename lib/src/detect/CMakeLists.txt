primesh_library(NAME detect
  SRCS bitmap.cc claim_outliers.cc coherent_labels.cc competition.cc cone.cc fillets.cc cylinder.cc detect_options.cc efficient_ransac.cc plane.cc
       shapes.cc sphere.cc torus.cc
  DEPS primesh::estimate primesh::cloud absl::strings absl::flat_hash_map absl::flat_hash_set)
