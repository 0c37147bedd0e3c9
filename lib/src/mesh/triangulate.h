// The one place that sees CGAL: a constrained Delaunay triangulation of a 2D domain bounded by
// closed polygons, refined by Delaunay refinement that never splits the polygons' edges (they are
// shared with neighbouring regions, which must see the same vertices).
#ifndef PRIMESH_SRC_MESH_TRIANGULATE_H_
#define PRIMESH_SRC_MESH_TRIANGULATE_H_

#include <array>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"

namespace primesh::mesh::internal {

struct Domain2 {
  std::vector<Eigen::Vector2d> points;
  // Closed polygons of indices into `points` (last → first). The domain is what lies inside an
  // odd number of them (an outer boundary and its holes).
  std::vector<std::vector<int>> loops;
};

struct Triangulation2 {
  // The domain's points first, with their indices (an input point that coincides with an
  // earlier one maps to it, see `input_vertex`), then the points refinement added.
  std::vector<Eigen::Vector2d> points;
  std::vector<int> input_vertex;              // per input point: its index in `points`
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise
  bool size_relaxed = false;                  // the size bound was relaxed to stay in budget
};

// max_edge: the longest triangle edge refinement aims for (domain units); min_angle_degrees: the
// smallest angle; max_points: a budget that relaxes max_edge when exceeded. kInvalidArgument for a
// domain CGAL rejects (its message), kInternal for anything else it throws.
absl::StatusOr<Triangulation2> Triangulate(const Domain2& domain, double max_edge,
                                           double min_angle_degrees, int max_points);

}  // namespace primesh::mesh::internal

#endif  // PRIMESH_SRC_MESH_TRIANGULATE_H_
