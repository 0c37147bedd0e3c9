# Tests of lib/io, one binary per source file.
primesh_test(NAME pcd_reader_test SRCS pcd_reader_test.cc DEPS primesh::io liblzf::liblzf)
primesh_test(NAME las_reader_test SRCS las_reader_test.cc DEPS primesh::io)
primesh_test(NAME ply_reader_test SRCS ply_reader_test.cc DEPS primesh::io primesh::testing)
primesh_test(NAME text_reader_test SRCS text_reader_test.cc DEPS primesh::io primesh::testing)
primesh_test(NAME ply_writer_test SRCS ply_writer_test.cc DEPS primesh::io)
primesh_test(NAME read_test SRCS read_test.cc DEPS primesh::io)
