# Tests of tests/testing: the scanner simulator, the benchmark scenes and the detection scoring.
primesh_test(NAME scanner_test SRCS scanner_test.cc DEPS primesh::testing primesh::detect)
primesh_test(NAME benchmark_scenes_test SRCS benchmark_scenes_test.cc DEPS primesh::testing)
primesh_test(NAME evaluation_test SRCS evaluation_test.cc DEPS primesh::testing)
