// Per-point estimation, the paper's §2.1: for every point its sampling radius ε_k, a normal, its
// noise σ_k and whether it is an outlier. Later stages read these instead of global thresholds.
//
//   EstimateOptions options;                    // the paper's defaults
//   PRIMESH_ASSIGN_OR_RETURN(PointEstimates e, Estimate(cloud, options, context));
//   for (size_t k = 0; k < cloud.size(); ++k)
//     if (!e.outlier[k]) Use(e.radius[k], e.sigma[k], e.normals[k]);
//
// The result is the same for any thread count: every point is computed from its own neighbourhood
// and the orientation pass is sequential.
#ifndef PRIMESH_ESTIMATE_ESTIMATE_H_
#define PRIMESH_ESTIMATE_ESTIMATE_H_

#include <cstdint>
#include <optional>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/core/run_context.h"

namespace primesh::estimate {

enum class NormalOrientation {
  // Towards the viewpoint when the cloud (or the options) give one, otherwise by propagation.
  kAuto,
  // Every normal faces the viewpoint: (viewpoint − p) · n ≥ 0.
  kTowardsViewpoint,
  // Consistent over the neighbour graph (Hoppe et al. 1992): a maximum spanning tree over
  // |n_i · n_j|, seeded per connected part at its highest point with its normal pointing away from
  // the part's centroid.
  kPropagate,
  // Leave the sign of each eigenvector as it comes.
  kNone,
};

struct EstimateOptions {
  // ε_k⁰ is the distance to the furthest of this many nearest neighbours (the point excluded).
  // Paper: 8.
  int initial_neighbors = 8;
  // ε_k^{l+1} = growth · ε_k^l. Paper: 1.5.
  double growth = 1.5;
  // Levels 0 … max_level are tried; a point that has not converged by then is an outlier.
  // Paper: 7 (ε reaches 1.5⁷ ≈ 17 × ε⁰).
  int max_level = 7;
  // A neighbourhood is surface-like when λ2/λ0 and λ2/λ1 are both below this. Paper: 0.5.
  double max_eigenvalue_ratio = 0.5;
  // Deviation from the paper, for its stated purpose of rejecting line-like neighbourhoods: the
  // eigenvalue ratios of a handful of points fluctuate so much that a scan line's cross-section
  // (λ1 ≈ λ2 in expectation) passes λ2/λ1 < 0.5 at about every other point. A level counts as a
  // surface only with at least this many neighbours (a statistically meaningful covariance) …
  int min_level_neighbors = 12;
  // … and with λ1/λ0 at least this: a line's λ1/λ0 falls as σ²/ε², a surface's stays near 1
  // once its neighbourhood spans the sampling anisotropy (which the level iteration ensures).
  double min_planarity = 0.1;
  // Two adjacent levels agree when |e2_l · e2_{l+1}| exceeds this. Paper: 0.98.
  double min_normal_agreement = 0.98;
  // The noise fit uses the neighbours within this multiple of ε_k. Paper: 1.5.
  double noise_radius_factor = 1.5;
  // The ε and σ fields are smoothed over the neighbours within this multiple of ε_k, with a
  // Gaussian of standard deviation ε_k (the paper's "variance ε_k", read dimensionally). Paper: 2.
  double smoothing_radius_factor = 2.0;
  // The paper's optional reciprocity test: a converged point is an outlier when its ε_k exceeds
  // this multiple of the median ε of the converged neighbours within ε_k — a point floating off a
  // surface only converges once its neighbourhood takes in a wide patch of that surface, whose own
  // points converged far sooner. 0 disables. Default 3 (about three levels of 1.5).
  double reciprocity_ratio = 3.0;
  // A converged point is an outlier when it lies further than this many σ from the height field
  // fitted to its neighbourhood (σ being that fit's own RMS residual). Not in the paper: a point
  // floating off a surface (a mixed pixel, a stray return) converges once its neighbourhood takes
  // in enough of that surface, and in a dense cloud its neighbours may be floating points too,
  // which defeats the reciprocity test; a surface point lies beyond 4σ with probability 6·10⁻⁵.
  // 0 disables. Default 4.
  double max_offset_sigmas = 4.0;
  // Not in the paper: a point whose level iteration did not converge takes the estimates of its
  // nearest converged neighbour when at least this fraction of its 2 · initial_neighbors nearest
  // points converged and it lies within max_offset_sigmas σ of their tangent plane (their mean,
  // that neighbour's normal and σ). On a curved surface at high noise — a tube whose radius is a
  // few σ, the paper's 2 % on a small cylinder — the window of levels that are surface-like
  // (wide enough to average the noise, narrow enough not to see the curvature) is one or two
  // levels wide, and whether two adjacent levels pass and agree is decided by the noise: a third
  // to a half of such a surface's points ended as outliers among neighbours that converged. Points
  // off any surface keep failing: their neighbours did not converge either, or they lie off their
  // plane (4σ when max_offset_sigmas is 0). 0 disables. Default 0.5.
  double adopt_converged_fraction = 0.5;
  NormalOrientation orientation = NormalOrientation::kAuto;
  // Overrides the cloud's viewpoint for kAuto and kTowardsViewpoint.
  std::optional<Eigen::Vector3d> viewpoint;

  // kInvalidArgument naming the first field out of range.
  absl::Status Validate() const;
};

struct PointEstimates {
  // Per point, in cloud order. For outliers radius is the last ε tried, sigma 0 and the normal the
  // last level's; later stages ignore them.
  std::vector<float> radius;             // ε_k, smoothed, input units
  std::vector<float> sigma;              // σ_k, smoothed, input units
  std::vector<Eigen::Vector3f> normals;  // unit, oriented as the options ask
  std::vector<uint8_t> outlier;          // 1 = outlier
  std::vector<uint8_t> level;            // the level l at which ε_k was accepted

  // Diagnostics.
  size_t not_converged = 0;          // outliers because no two adjacent levels agreed
  size_t pruned_by_reciprocity = 0;  // outliers by the reciprocity test
  size_t off_surface = 0;            // outliers by max_offset_sigmas
  size_t adopted_count = 0;          // inliers whose estimates are a converged neighbour's
  size_t oriented_parts = 0;         // parts seeded by propagation (0 with a viewpoint)
  NormalOrientation orientation_used = NormalOrientation::kNone;

  size_t outlier_count() const { return not_converged + pruned_by_reciprocity + off_surface; }
};

// Runs §2.1 on every point of `cloud` (internally over a spatially sorted copy with its own k-d
// tree; results come back in cloud order). Reports progress as
// stage "estimate". A cloud too small or too degenerate to hold a surface (fewer than
// initial_neighbors + 1 points, all identical, all on a line) is not an error: its points come
// out as outliers. kInvalidArgument for bad options or an invalid cloud; kCancelled /
// kDeadlineExceeded from the context.
absl::StatusOr<PointEstimates> Estimate(const cloud::PointCloud& cloud,
                                        const EstimateOptions& options, RunContext& context);

}  // namespace primesh::estimate

#endif  // PRIMESH_ESTIMATE_ESTIMATE_H_
