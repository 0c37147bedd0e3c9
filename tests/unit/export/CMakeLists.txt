# Tests of lib/export's mesh writers; Draco's decoders read the files back.
primesh_test(NAME mesh_export_test SRCS mesh_export_test.cc
             DEPS primesh::export draco::draco nlohmann_json::nlohmann_json)
