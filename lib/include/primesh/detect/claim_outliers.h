// After detection: the estimation outliers that lie on a detected shape among its points join it.
//
// Estimation (§2.1) flags a point as an outlier when no level of its neighbourhood is a surface.
// At high noise that also takes real surface points: where a neighbourhood wide enough to average
// the noise holds two faces (the foot of a cylinder on a plane, a box's edges) or is a half disc
// bent round a thin tube (an open rim) — at the paper's 2 % noise a quarter of a cylinder of
// radius 5σ. Estimation cannot tell them from clutter; the shapes can. A flagged point is claimed
// by a shape when most of its nearest inliers lie within twice their ε of it and carry that
// shape's label, and it lies within their tolerance of the shape (sigma_factor × their σ): it
// takes the label, its outlier flag is cleared, its normal becomes the shape's (signed like its
// neighbours'), its ε and σ its neighbours' mean. Mixed pixels, stray returns and scattered
// outliers stay outliers: they lie off the shapes, or among points that no shape holds.
// A shape that gained points is fitted again on all of them: the flagged points are not a
// random sample of a face's, since noise that moves a point into a solid brings the faces across
// into its neighbourhood; without them the CAD part's faces at 2 % noise lie up to 0.6 σ outside.
//
//   PRIMESH_ASSIGN_OR_RETURN(Detection d, Detect(cloud, estimates, options, context));
//   PRIMESH_ASSIGN_OR_RETURN(size_t claimed, ClaimOutliers(cloud, options, estimates, d, context));
#ifndef PRIMESH_DETECT_CLAIM_OUTLIERS_H_
#define PRIMESH_DETECT_CLAIM_OUTLIERS_H_

#include <cstddef>

#include "absl/status/statusor.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/core/run_context.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/estimate/estimate.h"

namespace primesh::detect {

// Claims estimation outliers for the detected shapes as described above, in place: `estimates`
// (outlier flag, normal, ε, σ and level of the claimed points; the diagnostic counters keep what
// estimation found) and `detection` (labels; each primitive's shape, point_count and rms). Uses
// `options.sigma_factor` and `options.min_sigma_fraction_of_radius` as Detect does. Returns how
// many points were claimed; the result does not depend on the thread count. kInvalidArgument when
// the estimates or the labels are not of this cloud's points, or a label is no primitive's;
// kCancelled / kDeadlineExceeded from the context.
absl::StatusOr<size_t> ClaimOutliers(const cloud::PointCloud& cloud, const DetectOptions& options,
                                     estimate::PointEstimates& estimates, Detection& detection,
                                     RunContext& context);

}  // namespace primesh::detect

#endif  // PRIMESH_DETECT_CLAIM_OUTLIERS_H_
