# Google Benchmark programs (not run by ctest); binaries land in build/bin/.
add_executable(estimate_bench estimate_bench.cc)
target_compile_definitions(estimate_bench PRIVATE PRIMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(estimate_bench PRIVATE primesh::estimate primesh::io primesh::testing
                      benchmark::benchmark)

add_executable(detect_bench detect_bench.cc)
target_compile_definitions(detect_bench PRIVATE PRIMESH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(detect_bench PRIVATE primesh::detect primesh::io primesh::testing
                      benchmark::benchmark)

# The simulated-scene benchmarks (plain programs printing Markdown tables).
add_library(primesh_bench_scene_runs STATIC scene_runs.cc)
target_link_libraries(primesh_bench_scene_runs PUBLIC primesh::detect primesh::estimate
                      primesh::testing absl::str_format)
add_executable(scenes_bench scenes_bench.cc)
target_link_libraries(scenes_bench PRIVATE primesh_bench_scene_runs)

# CGAL's Efficient RANSAC on the same scenes, for comparison only. CGAL itself (Debian
# libcgal-dev, header-only, GPL-3.0-or-later) is a required dependency now: the mesh module's
# triangulation (lib/src/mesh/triangulate.cc) uses it; primesh's detection never does.
include(CGAL_TBB_support OPTIONAL)
add_executable(cgal_ransac_bench cgal_ransac_bench.cc)
target_link_libraries(cgal_ransac_bench PRIVATE primesh_bench_scene_runs CGAL::CGAL)
if(TARGET CGAL::TBB_support)
  target_link_libraries(cgal_ransac_bench PRIVATE CGAL::TBB_support)
endif()

# Boundary curves through the pipeline on parts with known edges (a plain program).
add_executable(curves_bench curves_bench.cc)
target_link_libraries(curves_bench PRIVATE primesh::pipeline primesh::testing)

# scripts/bench: a simulated scene written to files (cloud, true labels, noise-free reference,
# true shapes), and CGAL's Efficient RANSAC and region growing on a cloud file (peers outside the
# library).
add_executable(export_scene export_scene.cc)
target_link_libraries(export_scene PRIVATE primesh::export primesh::io primesh::testing
                      nlohmann_json::nlohmann_json)
# The mesh stage alone on a reconstruction's primitives.json and curves.json.
add_executable(mesh_replay mesh_replay.cc)
target_link_libraries(mesh_replay PRIVATE primesh::mesh primesh::export
                      nlohmann_json::nlohmann_json)
add_executable(cgal_peers cgal_peers.cc)
target_link_libraries(cgal_peers PRIVATE primesh::detect primesh::io nlohmann_json::nlohmann_json
                      CGAL::CGAL)
target_include_directories(cgal_peers PRIVATE ${PROJECT_SOURCE_DIR})
if(TARGET CGAL::TBB_support)
  target_link_libraries(cgal_peers PRIVATE CGAL::TBB_support)
endif()

# Micro-benchmarks of the hot loops (k-NN batches, candidate scoring, CDT of a region); they use
# the detect and mesh modules' internal headers.
add_executable(hot_loops_bench hot_loops_bench.cc)
target_link_libraries(hot_loops_bench PRIVATE primesh::detect primesh::mesh primesh::cloud
                      primesh::testing benchmark::benchmark)
