# Tests of lib/mesh.
primesh_test(NAME mesh_test SRCS mesh_test.cc DEPS primesh::mesh primesh::boundary primesh::testing)
