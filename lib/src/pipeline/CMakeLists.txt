primesh_library(NAME pipeline
  SRCS artifacts.cc reconstruct.cc
  DEPS primesh::export primesh::mesh primesh::optimize primesh::boundary primesh::detect primesh::estimate
       primesh::io absl::strings
       nlohmann_json::nlohmann_json)
