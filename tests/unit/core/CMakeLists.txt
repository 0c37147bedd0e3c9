# Tests of lib/core, one binary per source file.
primesh_test(NAME run_context_test SRCS run_context_test.cc DEPS primesh::core)
primesh_test(NAME random_test SRCS random_test.cc DEPS primesh::core)
primesh_test(NAME parallel_test SRCS parallel_test.cc DEPS primesh::core)
