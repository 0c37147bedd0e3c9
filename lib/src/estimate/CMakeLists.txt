primesh_library(NAME estimate
  SRCS estimate.cc local_fit.cc options.cc orientation.cc
  DEPS primesh::cloud absl::strings)
