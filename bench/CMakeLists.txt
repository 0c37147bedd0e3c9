# Google Benchmark programs (not run by ctest); binaries land in build/bin/.
add_executable(estimate_bench estimate_bench.cc)
target_compile_definitions(estimate_bench PRIVATE PRIMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(estimate_bench PRIVATE primesh::estimate primesh::io primesh::testing
                      benchmark::benchmark)

add_executable(detect_bench detect_bench.cc)
target_compile_definitions(detect_bench PRIVATE PRIMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(detect_bench PRIVATE primesh::detect primesh::io primesh::testing
                      benchmark::benchmark)
