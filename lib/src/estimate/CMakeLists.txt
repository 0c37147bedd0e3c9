primesh_library(NAME estimate
  SRCS estimate.cc options.cc orientation.cc
  DEPS primesh::cloud absl::strings)
