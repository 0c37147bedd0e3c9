primesh_library(NAME optimize
  SRCS optimize.cc problem.cc shared_runs.cc
  DEPS primesh::boundary primesh::detect primesh::estimate primesh::cloud primesh::core
       absl::strings)
