// Internal to mesh: a closed polygon's self-crossings undone before it bounds a triangulated
// domain. An optimised curve can cross itself where noise folds it into a small twist (two
// consecutive edges swapped over); the constrained triangulation then splits the crossing
// edges at a new point and the parity rule leaves the twist's lobe outside the domain, a
// hole whose edges lie on no curve (cracks) round a vertex held by one fan on each side (a
// non-manifold vertex).
#ifndef PRIMESH_SRC_MESH_UNTANGLE_H_
#define PRIMESH_SRC_MESH_UNTANGLE_H_

#include <vector>

#include "Eigen/Core"

namespace primesh::mesh::internal {

// The polygon's vertex order (indices into `polygon`, closed last → first) with no two edges
// crossing: each crossing of edges (a, b) and (c, d) is undone by reversing the shorter of the
// two arcs between them (a 2-opt move, which joins a to c and b to d), so every vertex stays
// and every other edge too; each move shortens the perimeter, so it ends. `crossings` (if not
// null) gets the number of moves made.
std::vector<int> UntangledOrder(const std::vector<Eigen::Vector2d>& polygon,
                                size_t* crossings = nullptr);

}  // namespace primesh::mesh::internal

#endif  // PRIMESH_SRC_MESH_UNTANGLE_H_
