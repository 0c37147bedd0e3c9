add_executable(primesh main.cc detect.cc estimate.cc info.cc input.cc progress.cc reconstruct.cc
               remote.cc service_commands.cc)
target_link_libraries(primesh PRIVATE primesh::io primesh::estimate primesh::export primesh::detect
                      primesh::pipeline primesh::proto primesh::service_util CLI11::CLI11
                      nlohmann_json::nlohmann_json)
