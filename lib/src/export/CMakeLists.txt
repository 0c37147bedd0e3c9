primesh_library(NAME export
  SRCS curves_json.cc estimates_ply.cc primitives_json.cc
  DEPS primesh::io primesh::estimate primesh::detect primesh::optimize absl::strings nlohmann_json::nlohmann_json)
