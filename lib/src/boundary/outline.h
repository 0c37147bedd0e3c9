// Internal to boundary: the fallback loops of a plane whose boundary candidates close no loop.
// On a cluttered real scan a large plane's boundary runs through occlusion shadows and scan-line
// gaps wider than the candidates' link radius, so §2.3's flooding finds no closed path and the
// plane would get no region at all (the floor and the ceiling of a room scanned from one
// station). Its points still cover the region: the outline of their occupancy grid in the
// plane, closed by construction, stands in for the loops; the optimisation then fits it to the
// data like any other loop.
#ifndef PRIMESH_BOUNDARY_OUTLINE_H_
#define PRIMESH_BOUNDARY_OUTLINE_H_

#include <vector>

#include "candidates.h"
#include "primesh/detect/shapes.h"

namespace primesh::boundary::internal {

struct OutlineLoop {
  std::vector<Eigen::Vector3d> points;  // on the plane, the points on the left (seen against n)
  bool outer = true;
};

// The outer boundary and the holes of the largest connected part of the plane's points, on a
// grid of cells of `cell_factor` × the median ε_k (gaps of one cell closed first). Holes of
// fewer than `min_loop_points` loop points are left out. Empty when the points cover no cell.
std::vector<OutlineLoop> PlaneOutline(const detect::Plane& plane, const ShapePoints& points,
                                      double cell_factor, int min_loop_points);

}  // namespace primesh::boundary::internal

#endif  // PRIMESH_BOUNDARY_OUTLINE_H_
