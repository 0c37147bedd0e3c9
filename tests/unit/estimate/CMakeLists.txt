# Tests of lib/estimate.
primesh_test(NAME estimate_test SRCS estimate_test.cc DEPS primesh::estimate primesh::testing)
