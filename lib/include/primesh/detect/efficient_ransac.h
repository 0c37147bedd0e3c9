// Primitive detection, the paper's §2.2: Efficient RANSAC (Schnabel, Wahl, Klein 2007) with the
// paper's noise-adaptive support — a point supports a shape when its distance is below n·σ_k with
// its own estimated noise σ_k, and its normal agrees.
//
//   PRIMESH_ASSIGN_OR_RETURN(estimate::PointEstimates e, estimate::Estimate(cloud, {}, context));
//   DetectOptions options;                        // the paper's defaults, ν derived from the data
//   PRIMESH_ASSIGN_OR_RETURN(Detection d, Detect(cloud, e, options, context));
//   for (const Primitive& p : d.primitives) Use(p.shape, p.point_count, p.rms);
//   int32_t label_of_point_7 = d.labels[7];       // index into d.primitives, −1 = none
//
// Beyond the paper and Schnabel et al., each for a failure seen on noisy scans (the constants and
// their reasons are in efficient_ransac.cc): every candidate is refitted on the points of its
// minimal set's octree cell that support it, and refitted again on its connected support when it
// loses the comparison before extraction; a more complex shape fitted inside a curved shape's
// support replaces it when it explains 1.1× the points (a cone's zone taken by a sphere); a curved
// shape that a few planes explain as well in position and normal (a blurred edge) gives way to
// the best of them, and a support too sparse for a sampled surface (scattered outliers) is
// rejected; a new shape joins an extracted one when their joint
// refit explains 90 % of each as one connected piece; at the end smaller shapes that larger ones
// explain are dropped and every point goes to the shape it supports best — or, where shapes
// crossing at an angle both claim it, to the one most of its neighbours hold, so that noise does
// not speckle the labels along their intersection.
//
// The same input, estimates and seed give the same primitives and labels for any thread count.
#ifndef PRIMESH_DETECT_EFFICIENT_RANSAC_H_
#define PRIMESH_DETECT_EFFICIENT_RANSAC_H_

#include <cstdint>
#include <vector>

#include "absl/status/statusor.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/core/run_context.h"
#include "primesh/detect/shapes.h"
#include "primesh/estimate/estimate.h"

namespace primesh::detect {

struct DetectOptions {
  // A point supports a shape when its distance is below this multiple of its σ_k. Paper: 3
  // (> 99 % of a valid shape's points for a correct σ).
  double sigma_factor = 3.0;
  // σ_k below this fraction of ε_k is raised to it, so that noise-free or quantised data, whose
  // estimated σ is ~0, still have a usable tolerance. Default 0.05.
  double min_sigma_fraction_of_radius = 0.05;
  // Largest angle between a point's normal and the shape's normal at it, degrees, orientation
  // free. Default 25 (CGAL's normal_threshold 0.9). Noise-adaptive like the distance test: where
  // a point's normal is less certain than that — a PCA normal over radius ε_k tilts by about
  // σ_k / ε_k — its bound is atan(sigma_factor · σ_k / ε_k), at most 50° (a box's faces stay
  // apart). Scanner data (σ_k / ε_k below 0.15) keeps 25°; a densely sampled part at 2 % noise
  // (σ_k / ε_k ≈ 0.3) gets about 44°.
  double max_normal_deviation_degrees = 25.0;
  // The best candidate is extracted once the probability of having missed a better one is below
  // 1 − probability; detection stops once the probability of missing a shape of min_support
  // points is below 1 − probability. Paper (after Schnabel): 0.99.
  double probability = 0.99;
  // ν, the smallest shape worth reporting, in points — the points it is reported with, the bands
  // along its edges included, where blurred normals fail the search's own test; 0 = derived: 1 % of
  // the inlier points, at least 50 and at most 10 000 — the paper's 3 000–10 000 for 50k–2.4M-point
  // scans is 0.4–6 %; one percent keeps the small shapes of a CAD part, while planes that happen to
  // pass through scattered outliers (10 % of a scan) stay below it.
  size_t min_support = 0;
  // The connectivity bitmap's cell edge, as a multiple of the median ε_k of the support.
  // Default 2 (gaps narrower than about two sampling radii do not split a shape).
  double bitmap_cell_factor = 2.0;
  // A simpler shape (fewer degrees of freedom) replaces a detected one when its support on the
  // same points is at least this fraction of the detected shape's. Default 0.95.
  double simpler_shape_support_ratio = 0.95;
  // After the search, a shape is dropped when larger shapes explain at least this fraction of its
  // points (within twice their tolerance, normals within twice the deviation, next to their
  // bitmap).
  // Default 0.8.
  double redundant_support_ratio = 0.8;
  // Shape types to look for; all five by default.
  bool planes = true, spheres = true, cylinders = true, cones = true, tori = true;
  // Candidates drawn per round (evaluated in parallel). Default 64.
  int candidates_per_round = 64;
  uint64_t seed = 1;

  absl::Status Validate() const;
};

struct Primitive {
  Shape shape;
  size_t point_count = 0;
  double rms = 0.0;  // RMS distance of the support, input units
};

struct Detection {
  std::vector<Primitive> primitives;
  std::vector<int32_t> labels;  // per cloud point: index into primitives, −1 = none or outlier
  // Diagnostics.
  size_t min_support = 0;       // ν used
  size_t candidates_drawn = 0;  // minimal sets drawn
  size_t rounds = 0;
  size_t replaced_by_simpler = 0;
  size_t rejected_as_planes = 0;      // curved shapes that a few planes explained (blurred edges)
  size_t rejected_as_sparse = 0;      // supports too sparse for a surface (scattered outliers)
  size_t rejected_in_near_field = 0;  // shapes in the scanner's near field (its own returns)
  // Shapes a more complex one fitted in their support outgrew, or (a sphere over a boss) whose
  // points' normals a cylinder inside it follows far better.
  size_t replaced_by_complex = 0;
  size_t redundant_removed = 0;  // shapes whose points larger shapes explained
  size_t fillets_added = 0;      // tori rounding a cylinder's foot on a plane, found last
  size_t reassigned_points = 0;  // points whose label changed in the final reassignment
  size_t claimed_outliers = 0;   // estimation outliers claimed by ClaimOutliers
};

// kInvalidArgument for bad options or estimates not of the cloud's size; kCancelled /
// kDeadlineExceeded from the context. Progress is reported as stage "detect".
absl::StatusOr<Detection> Detect(const cloud::PointCloud& cloud,
                                 const estimate::PointEstimates& estimates,
                                 const DetectOptions& options, RunContext& context);

}  // namespace primesh::detect

#endif  // PRIMESH_DETECT_EFFICIENT_RANSAC_H_
