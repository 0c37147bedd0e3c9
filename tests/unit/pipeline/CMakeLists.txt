# Tests of lib/pipeline.
primesh_test(NAME reconstruct_test SRCS reconstruct_test.cc
             DEPS primesh::pipeline primesh::testing nlohmann_json::nlohmann_json)
