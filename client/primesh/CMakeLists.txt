add_executable(primesh main.cc detect.cc estimate.cc info.cc input.cc progress.cc)
target_link_libraries(primesh PRIVATE primesh::io primesh::estimate primesh::export primesh::detect CLI11::CLI11
                      nlohmann_json::nlohmann_json)
