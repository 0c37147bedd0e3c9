#include "tests/testing/ray_intersection.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace primesh::testing {
namespace {

// The real roots of a·x² + b·x + c in ascending order (the cancellation-free form).
int SolveQuadratic(double a, double b, double c, std::array<double, 2>& roots) {
  if (a == 0.0) {
    if (b == 0.0) return 0;
    roots[0] = -c / b;
    return 1;
  }
  const double discriminant = b * b - 4.0 * a * c;
  if (discriminant < 0.0) return 0;
  const double q = -0.5 * (b + std::copysign(std::sqrt(discriminant), b));
  if (q == 0.0) {  // b = c = 0
    roots[0] = 0.0;
    return 1;
  }
  roots[0] = q / a;
  roots[1] = c / q;
  if (roots[0] > roots[1]) std::swap(roots[0], roots[1]);
  return 2;
}

// The smallest of `roots` in (s_min, s_max] that `accept` takes.
template <typename Accept>
std::optional<double> FirstAccepted(const std::array<double, 2>& roots, int count, double s_min,
                                    double s_max, Accept accept) {
  for (int i = 0; i < count; ++i) {
    if (roots[i] > s_min && roots[i] <= s_max && accept(roots[i])) return roots[i];
  }
  return std::nullopt;
}

// A root of f in [a, b] where f(a) and f(b) differ in sign, to rounding.
template <typename F>
double Bisect(F f, double a, double b) {
  const bool negative_at_a = f(a) < 0.0;
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    if (m <= a || m >= b) break;
    if ((f(m) < 0.0) == negative_at_a) {
      a = m;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

// Splits the sorted `breaks` further at each root of f between consecutive breaks (where f changes
// sign), returning the roots.
template <typename F>
std::vector<double> RootsBetween(F f, const std::vector<double>& breaks) {
  std::vector<double> roots;
  for (size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double a = breaks[i], b = breaks[i + 1];
    const double fa = f(a), fb = f(b);
    if (fa == 0.0) {
      roots.push_back(a);
    } else if ((fa < 0.0) != (fb < 0.0) && fb != 0.0) {
      roots.push_back(Bisect(f, a, b));
    }
  }
  if (!breaks.empty() && f(breaks.back()) == 0.0) roots.push_back(breaks.back());
  return roots;
}

// The monic quartic s⁴ + c3·s³ + c2·s² + c1·s + c0 and its derivatives.
struct Quartic {
  double c3, c2, c1, c0;
  double D1(double s) const { return ((4.0 * s + 3.0 * c3) * s + 2.0 * c2) * s + c1; }
  // The second derivative's coefficients, highest power first.
  std::array<double, 3> D2() const { return {12.0, 6.0 * c3, 2.0 * c2}; }
};

// The torus in its own frame (x = reference, z = axis), with the ray in that frame.
struct LocalTorus {
  double major, minor;
  Eigen::Vector3d origin, direction;

  Eigen::Vector3d At(double s) const { return origin + s * direction; }
  double SignedDistance(double s) const {
    const Eigen::Vector3d p = At(s);
    return std::hypot(std::hypot(p.x(), p.y()) - major, p.z()) - minor;
  }
  // (|p|² + R² − r²)² − 4R²(x² + y²) along the ray; for R > r its sign is the signed distance's.
  Quartic Polynomial() const {
    const double b = origin.dot(direction);
    const double k = origin.squaredNorm() + major * major - minor * minor;
    const double r2 = 4.0 * major * major;
    const double dxy = direction.head<2>().squaredNorm();
    const double oxy = origin.head<2>().dot(direction.head<2>());
    return {4.0 * b, 4.0 * b * b + 2.0 * k - r2 * dxy, 4.0 * b * k - r2 * 2.0 * oxy,
            k * k - r2 * origin.head<2>().squaredNorm()};
  }
};

// The sign changes of the torus's signed distance along the ray in [lo, hi], ascending: the
// quartic is monotonic between its critical points, so each interval holds at most one.
std::vector<double> TorusCrossings(const LocalTorus& torus, double lo, double hi) {
  const Quartic q = torus.Polynomial();
  const std::array<double, 3> abc = q.D2();
  std::array<double, 2> inflections;
  const int n = SolveQuadratic(abc[0], abc[1], abc[2], inflections);
  std::vector<double> breaks = {lo};
  for (int i = 0; i < n; ++i) {
    if (inflections[i] > lo && inflections[i] < hi) breaks.push_back(inflections[i]);
  }
  breaks.push_back(hi);
  std::vector<double> critical = RootsBetween([&](double s) { return q.D1(s); }, breaks);
  std::vector<double> monotonic = {lo};
  for (double c : critical) {
    if (c > monotonic.back() && c < hi) monotonic.push_back(c);
  }
  monotonic.push_back(hi);
  return RootsBetween([&](double s) { return torus.SignedDistance(s); }, monotonic);
}

}  // namespace

bool InAngularRange(double angle, double begin, double extent) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  double offset = std::fmod(angle - begin, kTwoPi);
  if (offset < 0.0) offset += kTwoPi;
  return offset <= extent + 1e-12 || extent >= kTwoPi;
}

bool Contains(const PlanarRegion& g, const Eigen::Vector2d& xy) {
  bool inside = false;
  for (const std::vector<Eigen::Vector2d>& ring : g.rings) {
    for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
      const Eigen::Vector2d& a = ring[i];
      const Eigen::Vector2d& b = ring[j];
      if ((a.y() > xy.y()) != (b.y() > xy.y()) &&
          xy.x() < (b.x() - a.x()) * (xy.y() - a.y()) / (b.y() - a.y()) + a.x()) {
        inside = !inside;
      }
    }
  }
  return inside;
}

std::optional<double> FirstHit(const PlanarRegion& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max) {
  const Eigen::Vector3d n = g.e1.cross(g.e2);
  const double denominator = n.dot(direction);
  if (denominator == 0.0) return std::nullopt;
  const double s = n.dot(g.origin - origin) / denominator;
  if (!(s > s_min && s <= s_max)) return std::nullopt;
  const Eigen::Vector3d p = origin + s * direction - g.origin;
  if (!Contains(g, {p.dot(g.e1), p.dot(g.e2)})) return std::nullopt;
  return s;
}

std::optional<double> FirstHit(const SphereSurface& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max) {
  const Eigen::Vector3d w = origin - g.center;
  std::array<double, 2> roots;
  const int n =
      SolveQuadratic(1.0, 2.0 * w.dot(direction), w.squaredNorm() - g.radius * g.radius, roots);
  return FirstAccepted(roots, n, s_min, s_max, [](double) { return true; });
}

std::optional<double> FirstHit(const CylinderSurface& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max) {
  const Eigen::Vector3d w = origin - g.base;
  const Eigen::Vector3d d_perp = direction - direction.dot(g.axis) * g.axis;
  const Eigen::Vector3d w_perp = w - w.dot(g.axis) * g.axis;
  std::array<double, 2> roots;
  const int n = SolveQuadratic(d_perp.squaredNorm(), 2.0 * w_perp.dot(d_perp),
                               w_perp.squaredNorm() - g.radius * g.radius, roots);
  return FirstAccepted(roots, n, s_min, s_max, [&](double s) {
    const double h = (w + s * direction).dot(g.axis);
    return h >= 0.0 && h <= g.height;
  });
}

std::optional<double> FirstHit(const ConeSurface& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max) {
  const Eigen::Vector3d w = origin - g.apex;
  const double cos2 = std::pow(std::cos(g.half_angle), 2);
  const double da = direction.dot(g.axis), wa = w.dot(g.axis);
  std::array<double, 2> roots;
  const int n = SolveQuadratic(da * da - cos2, 2.0 * (da * wa - cos2 * direction.dot(w)),
                               wa * wa - cos2 * w.squaredNorm(), roots);
  return FirstAccepted(roots, n, s_min, s_max, [&](double s) {
    const double h = wa + s * da;
    return h >= g.min_height && h <= g.max_height;
  });
}

std::optional<double> FirstHit(const TorusSurface& g, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& direction, double s_min, double s_max) {
  const Eigen::Vector3d e1 = g.reference, e3 = g.axis, e2 = e3.cross(e1);
  const Eigen::Vector3d w = origin - g.center;
  const LocalTorus torus{g.major_radius,
                         g.minor_radius,
                         {w.dot(e1), w.dot(e2), w.dot(e3)},
                         {direction.dot(e1), direction.dot(e2), direction.dot(e3)}};
  // Every root lies within the bounding sphere of radius R + r around the centre.
  const double b = torus.origin.dot(torus.direction);
  const double reach = g.major_radius + g.minor_radius;
  const double c = torus.origin.squaredNorm() - reach * reach;
  if (b * b - c < 0.0) return std::nullopt;
  const double half = std::sqrt(b * b - c);
  const double lo = std::max(s_min, -b - half), hi = std::min(s_max, -b + half);
  if (!(lo < hi)) return std::nullopt;
  for (double s : TorusCrossings(torus, lo, hi)) {
    if (!(s > s_min && s <= s_max)) continue;
    const Eigen::Vector3d p = torus.At(s);
    const double theta = std::atan2(p.y(), p.x());
    const double psi = std::atan2(p.z(), std::hypot(p.x(), p.y()) - g.major_radius);
    if (InAngularRange(theta, g.theta_begin, g.theta_extent) &&
        InAngularRange(psi, g.psi_begin, g.psi_extent)) {
      return s;
    }
  }
  return std::nullopt;
}

}  // namespace primesh::testing
