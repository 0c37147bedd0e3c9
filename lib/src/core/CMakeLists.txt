primesh_library(NAME core
  SRCS parallel.cc random.cc run_context.cc
  DEPS absl::status absl::statusor absl::time absl::function_ref TBB::tbb)
