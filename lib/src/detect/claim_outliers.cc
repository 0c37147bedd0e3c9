#include "primesh/detect/claim_outliers.h"

#include <algorithm>
#include <cmath>
#include <optional>
#include <vector>

#include "absl/strings/str_cat.h"
#include "primesh/cloud/kd_tree.h"
#include "primesh/core/parallel.h"
#include "primesh/core/status_macros.h"

namespace primesh::detect {
namespace {

// A flagged point is judged among this many nearest inliers (estimation's own ε⁰ count) …
constexpr size_t kNeighbors = 8;
// … of which this many must carry one shape's label and lie within kReach times their own ε (a
// point beyond a shape's border is no point of it): the band along an edge between two shapes
// splits its neighbours between them and is claimed where one side clearly holds it.
constexpr int kVotes = 6;
constexpr float kReach = 2.0f;
// A shape is fitted again when the claimed points are at least this share of its points: the
// missing side of its noise (at 2 % noise 11–47 % of a face, a torus or a thin cylinder). A smaller
// share is a blurred band along an edge (0.1–4 % at 0.5 % noise), which would pull the fit off more
// than its few points set right — a cone's axis by 0.3° on the mixed test part.
constexpr double kMinRefitShare = 0.05;

struct Claim {
  int32_t label = -1;
  Eigen::Vector3f normal;
  float radius = 0, sigma = 0;
  uint8_t level = 0;
};

}  // namespace

absl::StatusOr<size_t> ClaimOutliers(const cloud::PointCloud& cloud, const DetectOptions& options,
                                     estimate::PointEstimates& estimates, Detection& detection,
                                     RunContext& context) {
  const size_t n = cloud.size();
  if (estimates.radius.size() != n || estimates.sigma.size() != n ||
      estimates.normals.size() != n || estimates.outlier.size() != n ||
      estimates.level.size() != n || detection.labels.size() != n) {
    return absl::InvalidArgumentError(absl::StrCat("ClaimOutliers: ", n, " points, but ",
                                                   estimates.outlier.size(), " estimates and ",
                                                   detection.labels.size(), " labels"));
  }
  const int32_t shapes = static_cast<int32_t>(detection.primitives.size());
  for (size_t k = 0; k < n; ++k) {
    if (detection.labels[k] < -1 || detection.labels[k] >= shapes) {
      return absl::InvalidArgumentError(absl::StrCat("ClaimOutliers: point ", k, " has label ",
                                                     detection.labels[k], " of ", shapes,
                                                     " primitives"));
    }
  }
  std::vector<uint32_t> inliers, flagged;
  std::vector<Eigen::Vector3f> inlier_positions;
  for (uint32_t k = 0; k < n; ++k) {
    if (estimates.outlier[k]) {
      flagged.push_back(k);
    } else {
      inliers.push_back(k);
      inlier_positions.push_back(cloud.positions[k]);
    }
  }
  if (flagged.empty() || inliers.size() < kNeighbors || detection.primitives.empty()) return 0;
  const cloud::KdTree tree(inlier_positions);
  std::vector<Claim> claims(flagged.size());
  PRIMESH_RETURN_IF_ERROR(
      ParallelFor(context, flagged.size(), 1024, [&](size_t begin, size_t end, size_t) {
        std::vector<cloud::Neighbor> hood;
        for (size_t f = begin; f < end; ++f) {
          const Eigen::Vector3f& p = cloud.positions[flagged[f]];
          tree.Knn(p, kNeighbors, hood);
          std::erase_if(hood, [&](const cloud::Neighbor& a) {
            const float reach = kReach * estimates.radius[inliers[a.index]];
            return a.squared_distance > reach * reach;
          });
          // The label most of them carry, the first (nearest) one on a tie.
          int32_t label = -1;
          int votes = 0;
          for (const cloud::Neighbor& a : hood) {
            const int32_t l = detection.labels[inliers[a.index]];
            if (l < 0 || l == label) continue;
            int count = 0;
            for (const cloud::Neighbor& b : hood) count += detection.labels[inliers[b.index]] == l;
            if (count > votes) {
              label = l;
              votes = count;
            }
          }
          if (votes < kVotes) continue;
          double tolerance = 0, radius = 0, sigma = 0;
          Eigen::Vector3d normals = Eigen::Vector3d::Zero();
          uint8_t level = 0;  // the nearest one's
          bool first = true;
          for (const cloud::Neighbor& a : hood) {
            const uint32_t k = inliers[a.index];
            if (detection.labels[k] != label) continue;
            tolerance += options.sigma_factor *
                         std::max<double>(estimates.sigma[k], options.min_sigma_fraction_of_radius *
                                                                  estimates.radius[k]);
            radius += estimates.radius[k];
            sigma += estimates.sigma[k];
            normals += estimates.normals[k].cast<double>();
            if (first) level = estimates.level[k];
            first = false;
          }
          const Shape& shape = detection.primitives[label].shape;
          const Eigen::Vector3d x = p.cast<double>();
          if (!(Distance(shape, x) < tolerance / votes)) continue;
          Eigen::Vector3d normal = NormalAt(shape, x);
          if (normal.dot(normals) < 0) normal = -normal;
          claims[f] = {label, normal.cast<float>(), static_cast<float>(radius / votes),
                       static_cast<float>(sigma / votes), level};
        }
      }));
  // Decided on the labels and estimates as Detect left them, so the order does not matter.
  std::vector<size_t> added(detection.primitives.size(), 0);
  size_t claimed = 0;
  for (size_t f = 0; f < flagged.size(); ++f) {
    const Claim& c = claims[f];
    if (c.label < 0) continue;
    const uint32_t k = flagged[f];
    detection.labels[k] = c.label;
    estimates.outlier[k] = 0;
    estimates.normals[k] = c.normal;
    estimates.radius[k] = c.radius;
    estimates.sigma[k] = c.sigma;
    estimates.level[k] = c.level;
    ++added[c.label];
    ++claimed;
  }
  // The claimed points complete each support, and the shape is fitted again on all of it:
  // estimation flags the points that noise moved into a solid more often than those it moved out
  // (their neighbourhoods reach the faces across), so a support without them lies off the surface
  // — at the CAD part's 2 % noise its thin faces by up to 0.6 σ, outwards.
  std::vector<std::vector<Eigen::Vector3d>> points(shapes), normals(shapes);
  for (uint32_t k = 0; k < n; ++k) {
    const int32_t l = detection.labels[k];
    if (l < 0 || added[l] == 0) continue;
    points[l].push_back(cloud.positions[k].cast<double>());
    normals[l].push_back(estimates.normals[k].cast<double>());
  }
  for (int32_t s = 0; s < shapes; ++s) {
    if (added[s] == 0) continue;
    Primitive& p = detection.primitives[s];
    if (static_cast<double>(added[s]) >= kMinRefitShare * static_cast<double>(points[s].size())) {
      if (std::optional<Shape> refit = Refit(p.shape, points[s], normals[s])) p.shape = *refit;
    }
    double squared = 0.0;
    for (const Eigen::Vector3d& x : points[s]) {
      const double d = Distance(p.shape, x);
      squared += d * d;
    }
    p.point_count = points[s].size();
    p.rms = std::sqrt(squared / static_cast<double>(p.point_count));
  }
  detection.claimed_outliers = claimed;
  return claimed;
}

}  // namespace primesh::detect
