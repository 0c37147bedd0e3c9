primesh_library(NAME export
  SRCS estimates_ply.cc primitives_json.cc
  DEPS primesh::io primesh::estimate primesh::detect absl::strings nlohmann_json::nlohmann_json)
