# Tests of lib/optimize.
primesh_test(NAME optimize_test SRCS optimize_test.cc DEPS primesh::optimize primesh::testing)
