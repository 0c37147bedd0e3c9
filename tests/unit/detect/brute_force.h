// Ground truth for the shapes' Distance and NormalAt that shares nothing with their closed forms:
// the nearest point of a parametric surface X(s, t), found by a dense grid over the parameter box
// and then by repeatedly zooming in on the best sample, and the normal there from finite
// differences of X.
//
//   NearestSample n = BruteForceNearest(surface, p, {0, 10, false}, {0, 2π, true});
//   Eigen::Vector3d normal = FiniteDifferenceNormal(surface, n.s, n.t, 1e-6, 1e-6);
#ifndef PRIMESH_TESTS_UNIT_DETECT_BRUTE_FORCE_H_
#define PRIMESH_TESTS_UNIT_DETECT_BRUTE_FORCE_H_

#include <algorithm>
#include <cmath>
#include <limits>

#include "Eigen/Core"
#include "Eigen/Geometry"

namespace primesh::detect::ground_truth {

// A parameter's range; a periodic one wraps instead of clamping.
struct ParameterRange {
  double lo, hi;
  bool periodic;
};

struct NearestSample {
  double s, t;
  double distance;
  bool s_at_bound, t_at_bound;  // the minimiser sits on a clamped end of its range
};

// `surface(s, t)` returns the point X(s, t). The coarse grid has `coarse` samples per parameter;
// then windows of ±2 steps around the best point, 11 samples per parameter, follow it; the step
// shrinks by 0.4 whenever the best point stays put (`rounds` shrinks reach ~1e-16 of the range).
template <typename Surface>
NearestSample BruteForceNearest(const Surface& surface, const Eigen::Vector3d& p,
                                ParameterRange s_range, ParameterRange t_range, int coarse = 256,
                                int rounds = 40) {
  auto clamp = [](double x, const ParameterRange& r) {
    return r.periodic ? x : std::clamp(x, r.lo, r.hi);
  };
  NearestSample best{0, 0, std::numeric_limits<double>::infinity(), false, false};
  auto consider = [&](double s, double t) {
    s = clamp(s, s_range);
    t = clamp(t, t_range);
    const double d = (surface(s, t) - p).norm();
    if (d < best.distance) best = {s, t, d, false, false};
  };
  double ds = (s_range.hi - s_range.lo) / (s_range.periodic ? coarse : coarse - 1);
  double dt = (t_range.hi - t_range.lo) / (t_range.periodic ? coarse : coarse - 1);
  for (int i = 0; i < coarse; ++i) {
    for (int j = 0; j < coarse; ++j) consider(s_range.lo + i * ds, t_range.lo + j * dt);
  }
  // A pattern search: the window follows the best sample and shrinks only once it stays put, so
  // that a narrow valley across the grid is followed rather than lost.
  for (int round = 0, shrinks = 0; round < 50 * rounds && shrinks < rounds; ++round) {
    const double s0 = best.s, t0 = best.t;
    for (int i = -5; i <= 5; ++i) {
      for (int j = -5; j <= 5; ++j) consider(s0 + 0.4 * i * ds, t0 + 0.4 * j * dt);
    }
    if (best.s == s0 && best.t == t0) {
      ds *= 0.4;
      dt *= 0.4;
      ++shrinks;
    }
  }
  best.s_at_bound = !s_range.periodic && (best.s == s_range.lo || best.s == s_range.hi);
  best.t_at_bound = !t_range.periodic && (best.t == t_range.lo || best.t == t_range.hi);
  return best;
}

// The unit normal ∂X/∂s × ∂X/∂t at (s, t) from central differences (steps hs, ht), in the
// direction of the cross product: the caller orients it.
template <typename Surface>
Eigen::Vector3d FiniteDifferenceNormal(const Surface& surface, double s, double t, double hs,
                                       double ht) {
  const Eigen::Vector3d xs = (surface(s + hs, t) - surface(s - hs, t)) / (2 * hs);
  const Eigen::Vector3d xt = (surface(s, t + ht) - surface(s, t - ht)) / (2 * ht);
  return xs.cross(xt).normalized();
}

// A unit vector perpendicular to the unit a, built differently from the library's frame so that
// the tests' parameterisations are independent of it.
inline Eigen::Vector3d AnyPerpendicular(const Eigen::Vector3d& a) {
  const Eigen::Vector3d helper =
      std::abs(a.x()) < 0.6 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  return a.cross(helper).normalized();
}

}  // namespace primesh::detect::ground_truth

#endif  // PRIMESH_TESTS_UNIT_DETECT_BRUTE_FORCE_H_
