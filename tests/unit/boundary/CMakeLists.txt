# Tests of lib/boundary.
primesh_test(NAME boundary_test SRCS boundary_test.cc DEPS primesh::boundary primesh::testing)
primesh_test(NAME outline_test SRCS outline_test.cc DEPS primesh::boundary primesh::testing)
# The internal header under test.
target_include_directories(outline_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/src/boundary)
