primesh_library(NAME export
  SRCS estimates_ply.cc
  DEPS primesh::io primesh::estimate absl::strings)
