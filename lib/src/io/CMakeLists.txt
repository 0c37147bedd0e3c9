primesh_library(NAME io
  SRCS cloud_builder.cc las_reader.cc pcd_reader.cc ply_reader.cc ply_writer.cc read.cc
       text_reader.cc
  DEPS primesh::cloud absl::strings liblzf::liblzf)
