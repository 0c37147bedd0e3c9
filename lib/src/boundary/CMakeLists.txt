primesh_library(NAME boundary
  SRCS boundary.cc borrowed_holes.cc candidates.cc loops.cc outline.cc
  DEPS primesh::detect primesh::estimate primesh::cloud primesh::core absl::strings)
