# Ground-truth generators and matchers shared by the tests and benchmarks.
add_library(primesh_testing STATIC generators.cc)
add_library(primesh::testing ALIAS primesh_testing)
target_include_directories(primesh_testing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(primesh_testing PUBLIC primesh::cloud)
