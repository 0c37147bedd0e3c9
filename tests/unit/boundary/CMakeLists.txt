# Tests of lib/boundary.
primesh_test(NAME boundary_test SRCS boundary_test.cc DEPS primesh::boundary primesh::testing)
