primesh_library(NAME io
  SRCS cloud_builder.cc las_reader.cc pcd_reader.cc ply_reader.cc ply_writer.cc read.cc
       text_reader.cc
       atomic_file.cc ply_ascii_body.cc ply_binary_body.cc ply_header.cc ply_types.cc
       text_columns.cc text_scanning.cc
       las_header.cc pcd_header.cc write_file.cc
  DEPS primesh::cloud absl::strings liblzf::liblzf)
