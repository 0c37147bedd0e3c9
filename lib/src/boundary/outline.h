// Internal to boundary: the fallback loops of a plane, a cylinder or a cone whose boundary
// candidates close no outer loop.
// On a cluttered real scan a large plane's boundary runs through occlusion shadows and scan-line
// gaps wider than the candidates' link radius, so §2.3's flooding finds no closed outer path (at
// most a hole) and the plane would get no region at all (the floor and the ceiling of a room
// scanned from one station). Its points still cover the region: the outline of their occupancy grid
// in the plane, closed by construction, stands in for the loops; the optimisation then fits it to
// the data like any other loop. A pipe seen from one side fares the same: its boundary runs
// along the silhouettes, where the scan grazes the surface and its points thin out, and past
// the supports that occlude it; its unrolled surface (radius · angle, height) takes the plane's
// place.
#ifndef PRIMESH_BOUNDARY_OUTLINE_H_
#define PRIMESH_BOUNDARY_OUTLINE_H_

#include <vector>

#include "candidates.h"
#include "primesh/detect/shapes.h"

namespace primesh::boundary::internal {

struct OutlineLoop {
  std::vector<Eigen::Vector3d> points;  // on the shape, its points on the left (seen against n)
  bool outer = true;
};

// The outer boundary and the holes of the largest connected part of the plane's points, on a
// grid of cells of `cell_factor` × the median ε_k (gaps of one cell closed first). Holes of
// fewer than `min_loop_points` loop points are left out. Empty when the points cover no cell.
std::vector<OutlineLoop> PlaneOutline(const detect::Plane& plane, const ShapePoints& points,
                                      double cell_factor, int min_loop_points);

// As PlaneOutline, in the cylinder's unrolled surface, cut open in the widest gap between the
// points' angles about the axis. Empty also for a band round the whole axis (no gap of two
// cells), which this outline cannot bound.
std::vector<OutlineLoop> CylinderOutline(const detect::Cylinder& cylinder,
                                         const ShapePoints& points, double cell_factor,
                                         int min_loop_points);

// As PlaneOutline, in the cone's nappe seen along its axis: a ceiling that a scanner's range bias
// bends into a cone of 88° round the station is one region with the blind spot round its apex.
// A loop round the apex bounds a cap or a band and is outer, as BoundaryLoop has it.
std::vector<OutlineLoop> ConeOutline(const detect::Cone& cone, const ShapePoints& points,
                                     double cell_factor, int min_loop_points);

}  // namespace primesh::boundary::internal

#endif  // PRIMESH_BOUNDARY_OUTLINE_H_
