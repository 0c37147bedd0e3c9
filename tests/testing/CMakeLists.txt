# Ground-truth generators, the scanner simulator, the benchmark scenes and the detection scoring
# shared by the tests and benchmarks.
add_library(primesh_testing STATIC
  analytic_scene.cc
  benchmark_scenes.cc
  evaluation.cc
  generators.cc
  ray_intersection.cc
  scanner.cc)
add_library(primesh::testing ALIAS primesh_testing)
target_include_directories(primesh_testing PUBLIC ${PROJECT_SOURCE_DIR})
# Only detect's shape structs (header-only use); the testing library does not link primesh::detect.
target_link_libraries(primesh_testing PUBLIC primesh::cloud primesh::core)
