// Paper §2.3: the closed boundary curves of every detected shape — outer boundaries and holes,
// on curved shapes too — found from the shape's own points.
//
//   PRIMESH_ASSIGN_OR_RETURN(boundary::BoundaryCurves curves,
//                            boundary::FindBoundaries(cloud, estimates, detection,
//                                                     boundary::BoundaryOptions{}, context));
//   for (const boundary::BoundaryLoop& loop : curves.loops) Draw(loop.points);
//
// The work happens on each shape's surface in 3D, in the tangent plane of each point, rather
// than in the shapes' 2D parameter domains: it needs no charts, so seams and poles never cut a
// loop, and a cylinder band's two loops each go once round it like any other loop.
#ifndef PRIMESH_BOUNDARY_BOUNDARY_H_
#define PRIMESH_BOUNDARY_BOUNDARY_H_

#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/core/run_context.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/estimate/estimate.h"

namespace primesh::boundary {

struct BoundaryOptions {
  // A point's neighbours are its shape's points within this multiple of its ε_k. Paper: 2.
  double neighbor_radius_factor = 2.0;
  // The tangent plane around a point is cut into this many angular sectors. Paper: 7.
  int sectors = 7;
  // A point is a boundary candidate when at least this many adjacent sectors hold no neighbour.
  // Paper: 2.
  int min_empty_adjacent_sectors = 2;
  // Candidates closer than this multiple of ε_k to a kept candidate are pruned. Paper: 0.1.
  double prune_radius_factor = 0.1;
  // The moving-least-squares curve through a candidate uses it and this many nearest candidates.
  // Paper: 7.
  int smoothing_neighbors = 7;
  // Each candidate links to this many closest candidates ahead of it along its tangent and as
  // many behind. Paper: 2.
  int graph_neighbors = 2;
  // A candidate links only to candidates within this multiple of its ε_k; gaps wider than that
  // end a curve. Default 4 (twice the neighbourhood, since pruning thins candidates).
  double link_radius_factor = 4.0;
  // Loops are flooded from this many random seeds and the longest is kept. Paper: 10.
  int loop_seeds = 10;
  // Loops with fewer points are dropped. Paper: 10.
  int min_loop_points = 10;
  uint64_t seed = 1;

  // kInvalidArgument naming the first field out of range.
  absl::Status Validate() const;
};

struct BoundaryLoop {
  int primitive = -1;  // index into Detection::primitives
  // True for an outer boundary, false for a hole. Loops run with their shape's points on the
  // left (seen against the shape's normal), so an outer boundary runs counter-clockwise; a loop
  // that winds round a cylinder, cone or torus bounds a band and is outer.
  bool outer = true;
  std::vector<Eigen::Vector3d> points;  // on the shape, in loop order; closed (last → first)
  std::vector<float> radius;            // ε_k of the data point each loop point came from
  std::vector<float> sigma;             // σ_k of that data point
};

struct BoundaryCurves {
  std::vector<BoundaryLoop> loops;  // grouped by primitive, in primitive order
  // Diagnostics.
  size_t candidates = 0;  // boundary candidates after pruning
  size_t pruned = 0;      // candidates pruned as too close to another
};

// kInvalidArgument for bad options or inputs not of the cloud's size; kCancelled /
// kDeadlineExceeded from the context. No primitives give no loops. Progress: stage "boundary".
absl::StatusOr<BoundaryCurves> FindBoundaries(const cloud::PointCloud& cloud,
                                              const estimate::PointEstimates& estimates,
                                              const detect::Detection& detection,
                                              const BoundaryOptions& options, RunContext& context);

}  // namespace primesh::boundary

#endif  // PRIMESH_BOUNDARY_BOUNDARY_H_
