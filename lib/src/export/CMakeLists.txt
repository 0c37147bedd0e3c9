# Draco (Apache-2.0) is used in mesh_drc.cc and mesh_glb.cc only.
primesh_library(NAME export
  SRCS curves_json.cc estimates_ply.cc mesh_check.cc mesh_drc.cc mesh_glb.cc mesh_obj.cc
       mesh_ply.cc primitives_json.cc
  DEPS primesh::io primesh::estimate primesh::detect primesh::optimize primesh::mesh absl::strings
       absl::status absl::statusor nlohmann_json::nlohmann_json)
target_link_libraries(primesh_export PRIVATE draco::draco)
