# CGAL (header-only, GPL-3.0-or-later) is used in triangulate.cc only.
primesh_library(NAME mesh SRCS charts.cc checks.cc edge_index.cc mesh.cc orient.cc repair.cc
                     triangulate.cc unanswered.cc untangle.cc
                DEPS primesh::optimize primesh::detect primesh::cloud primesh::core absl::strings
                     absl::status absl::statusor)
target_link_libraries(primesh_mesh PRIVATE CGAL::CGAL)
