# Tests of lib/optimize.
primesh_test(NAME optimize_test SRCS optimize_test.cc DEPS primesh::optimize primesh::testing)
primesh_test(NAME shared_runs_test SRCS shared_runs_test.cc DEPS primesh::optimize)
# The internal header under test.
target_include_directories(shared_runs_test PRIVATE ${PROJECT_SOURCE_DIR}/lib/src/optimize)
