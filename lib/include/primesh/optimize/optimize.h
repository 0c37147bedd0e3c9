// Paper §2.4: the boundary loops moved to their most probable positions (MAP, as an energy in
// negative log space) — close to their shape's data, smooth, on their shape, and where two shapes
// meet on both of them, with the corners where three meet held on all three. Afterwards the curves
// of neighbouring shapes share their intersection points: the same positions, so that a mesh can
// be stitched along them without cracks.
//
//   PRIMESH_ASSIGN_OR_RETURN(optimize::OptimizedCurves curves,
//                            optimize::OptimizeBoundaries(cloud, estimates, detection, loops,
//                                                         optimize::OptimizeOptions{}, context));
#ifndef PRIMESH_OPTIMIZE_OPTIMIZE_H_
#define PRIMESH_OPTIMIZE_OPTIMIZE_H_

#include <string_view>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/boundary/boundary.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/core/run_context.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/estimate/estimate.h"

namespace primesh::optimize {

struct OptimizeOptions {
  // Non-linear conjugate-gradient iterations. Paper: about 20 suffice.
  int iterations = 20;
  // σ_lap of the Laplacian term, as a multiple of the loop point's ε_k (the paper's 1.0 was for
  // data of unit scale).
  double laplacian_sigma_factor = 1.0;
  // σ_prim of the shape terms, as a multiple of ε_k. Default 0.1: ten times stiffer than the
  // smoothing, so that curves stay on their shapes and meet their neighbours.
  double primitive_sigma_factor = 0.1;
  // A loop point is an intersection point of a neighbouring shape when it lies within this
  // multiple of its ε_k of that shape and of one of that shape's boundary points. The paper: 1;
  // default 2, since each shape's support ends about one ε short of the shared edge (the
  // blurred points there are split between the two shapes).
  double intersection_radius_factor = 2.0;
  // Intersection and corner labels are recomputed every this many iterations (the energy is
  // monotone between relabellings). Default 10.
  int relabel_every = 10;

  // kInvalidArgument naming the first field out of range.
  absl::Status Validate() const;
};

enum class PointKind { kRegular, kIntersection, kCorner };

// "regular", "intersection", "corner".
std::string_view PointKindName(PointKind kind);

struct Curve {
  int primitive = -1;                      // index into Detection::primitives
  bool outer = true;                       // as boundary::BoundaryLoop::outer
  std::vector<Eigen::Vector3d> points;     // closed, in loop order
  std::vector<PointKind> kinds;            // per point
  std::vector<std::vector<int>> adjacent;  // per point: the other shapes it lies on (ascending)
};

struct OptimizedCurves {
  std::vector<Curve> curves;  // one per input loop, in the same order
  // The energy before the first iteration and after each one.
  std::vector<double> energy;
  // Iterations after which the labels were recomputed (the energy's terms change there).
  std::vector<int> relabeled_after;
  size_t shared_points = 0;  // intersection points snapped to a neighbour's
};

// kInvalidArgument for bad options or inputs not of the cloud's size; kCancelled /
// kDeadlineExceeded from the context. No loops give no curves. Progress: stage "optimize".
absl::StatusOr<OptimizedCurves> OptimizeBoundaries(const cloud::PointCloud& cloud,
                                                   const estimate::PointEstimates& estimates,
                                                   const detect::Detection& detection,
                                                   const boundary::BoundaryCurves& loops,
                                                   const OptimizeOptions& options,
                                                   RunContext& context);

}  // namespace primesh::optimize

#endif  // PRIMESH_OPTIMIZE_OPTIMIZE_H_
