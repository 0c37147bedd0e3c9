// Internal to detect: the points detection works on — the inliers of the estimate, sorted by
// Morton code for local sampling — with each point's own tolerance (§2.2: n·σ_k).
#ifndef PRIMESH_DETECT_WORKING_SET_H_
#define PRIMESH_DETECT_WORKING_SET_H_

#include <cmath>
#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "primesh/detect/shapes.h"
#include "probe.h"

namespace primesh::detect::internal {

struct WorkingSet {
  std::vector<Eigen::Vector3d> position;
  std::vector<Eigen::Vector3d> normal;
  std::vector<float> tolerance;  // largest supporting distance: n · max(σ_k, f · ε_k)
  std::vector<float> radius;     // ε_k
  // cos of the largest normal deviation for point k: the option's angle, or atan(n · σ_k / ε_k)
  // where the point's normal is that uncertain; loose_normal_cos for the final assignment.
  std::vector<float> min_normal_cos;
  std::vector<float> loose_normal_cos;
  std::vector<uint32_t> cloud_index;

  size_t size() const { return position.size(); }

  // §2.2's support test: close within the point's own tolerance, normal agreeing (either sign).
  // `S` is a Probe of Shape or of one of its types (a loop over many points probes the shape
  // once, and dispatches on its type once), or the shape itself.
  template <class S>
  bool Supports(const Probe<S>& probe, uint32_t i) const {
    double distance;
    Eigen::Vector3d n;
    return probe.Near(position[i], tolerance[i], &distance, &n) &&
           std::abs(n.dot(normal[i])) >= min_normal_cos[i];
  }
  template <class S>
  bool Supports(const S& shape, uint32_t i) const {
    return Supports(Probe<S>(shape), i);
  }

  // How well point i supports the shape, in [0, 1]: 0 when it does not, else the product of
  // 1 − (distance / tolerance)² and the normal agreement rescaled from [min_normal_cos, 1]
  // (an MSAC-style truncated score). Candidates are ranked by the sum: a shape that only grazes
  // many points — a cone fitted into the corner of a box touches each face along a strip of
  // points at the edge of its tolerance — scores far below one that runs through them. `S` as
  // for Supports.
  template <class S>
  double SupportWeight(const Probe<S>& probe, uint32_t i) const {
    double distance;
    Eigen::Vector3d n;
    if (!probe.Near(position[i], tolerance[i], &distance, &n)) return 0.0;
    const double d = distance / tolerance[i];
    const double c = std::abs(n.dot(normal[i]));
    const double c0 = min_normal_cos[i];
    if (c < c0) return 0.0;
    return (1.0 - d * d) * (c - c0) / (1.0 - c0);
  }
  template <class S>
  double SupportWeight(const S& shape, uint32_t i) const {
    return SupportWeight(Probe<S>(shape), i);
  }
};

}  // namespace primesh::detect::internal

#endif  // PRIMESH_DETECT_WORKING_SET_H_
