// The cylinder (paper §2.2; Schnabel et al. 2007 §4.1): two oriented points, a geometric
// least-squares refit over a minimal parameterisation of the axis.
#include <algorithm>
#include <cmath>

#include "Eigen/Geometry"
#include "least_squares.h"
#include "primesh/detect/shapes.h"
#include "probe.h"

namespace primesh::detect {
namespace {

// Normals closer to parallel than this sine (0.0057°) give no axis: n1 × n2 is rounding. Same
// bound as the sphere's.
constexpr double kMinNormalSine = 1e-4;
// The two projected points' distances to the constructed axis may differ by at most this factor
// (as for the sphere): on a cylinder the projected normal lines meet at the axis at distance r
// from both points; pairs from other surfaces give unequal distances.
constexpr double kMaxRadiusRatio = 1.5;

// The foot of the perpendicular from the origin to the line through x along the unit a.
Eigen::Vector3d Foot(const Eigen::Vector3d& x, const Eigen::Vector3d& a) {
  return x - x.dot(a) * a;
}

// x = (α, β, s, t, r) relative to the initial cylinder, with (b1, b2) ⟂ a0: axis ∝ a0 + α·b1 +
// β·b2 and axis point c0 + s·b1 + t·b2. Five parameters for five degrees of freedom (no gauge
// freedom along the axis, no sign or norm of the axis to fix), valid while the axis turns by less
// than ~90°, which a refit of a RANSAC candidate never needs.
struct CylinderProblem {
  std::span<const Eigen::Vector3d> points;
  Eigen::Vector3d a0, b1, b2, c0;

  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    const double radius = x[4];
    if (!(radius > 0.0)) return false;
    const Eigen::Vector3d u = a0 + x[0] * b1 + x[1] * b2;
    const double u_norm = u.norm();
    const Eigen::Vector3d a = u / u_norm;
    const Eigen::Vector3d q = c0 + x[2] * b1 + x[3] * b2;
    r->resize(static_cast<Eigen::Index>(points.size()));
    if (jacobian) jacobian->resize(r->size(), 5);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d w = points[i] - q;
      const double h = w.dot(a);
      const Eigen::Vector3d d = w - h * a;
      const double rho = d.norm();
      const auto row = static_cast<Eigen::Index>(i);
      (*r)[row] = rho - radius;
      if (jacobian) {
        // ∂ρ/∂a = −h·d̂ᵀ (d̂ ⟂ a) and ∂a/∂α = (I − a·aᵀ)·b1 / |u|, so ∂ρ/∂α = −h·(d̂·b1)/|u|;
        // ∂ρ/∂q = −d̂ᵀ.
        const Eigen::Vector3d dir = rho > 0.0 ? Eigen::Vector3d(d / rho) : Eigen::Vector3d::Zero();
        const double db1 = dir.dot(b1), db2 = dir.dot(b2);
        jacobian->row(row) << -h * db1 / u_norm, -h * db2 / u_norm, -db1, -db2, -1.0;
      }
    }
    return true;
  }
};

}  // namespace

double SignedDistance(const Cylinder& s, const Eigen::Vector3d& p) {
  return internal::Probe<Cylinder>(s).SignedDistance(p);
}

double Distance(const Cylinder& s, const Eigen::Vector3d& p) {
  return std::abs(SignedDistance(s, p));
}

Eigen::Vector3d NormalAt(const Cylinder& s, const Eigen::Vector3d& p) {
  return internal::Probe<Cylinder>(s).NormalAt(p);
}

// The angle about the axis from the fixed reference b1 of PerpendicularBasis(axis), times the
// radius, u ∈ (−π·r, π·r] (seam at the −b1 side); the height along the axis from axis_point.
Eigen::Vector2d Parameterize(const Cylinder& s, const Eigen::Vector3d& p) {
  Eigen::Vector3d b1, b2;
  internal::PerpendicularBasis(s.axis, &b1, &b2);
  const Eigen::Vector3d w = p - s.axis_point;
  return {s.radius * std::atan2(w.dot(b2), w.dot(b1)), w.dot(s.axis)};
}

// Axis n1 × n2; in the plane perpendicular to it the two normal lines meet on the axis (Schnabel
// et al. §4.1). The axis is given a canonical sign (z > 0, ties broken by y, then x) so that the
// result does not depend on the order of the points or the signs of the normals.
std::optional<Cylinder> FitCylinder(std::span<const Eigen::Vector3d> points,
                                    std::span<const Eigen::Vector3d> normals) {
  if (points.size() != 2 || normals.size() != 2) return std::nullopt;
  const Eigen::Vector3d n1 = normals[0].normalized();
  const Eigen::Vector3d n2 = normals[1].normalized();
  if (!points[0].allFinite() || !points[1].allFinite() || !n1.allFinite() || !n2.allFinite()) {
    return std::nullopt;
  }
  Eigen::Vector3d axis = n1.cross(n2);
  const double sine = axis.norm();
  if (!(sine >= kMinNormalSine)) return std::nullopt;
  axis /= sine;
  if (axis.z() < 0.0 ||
      (axis.z() == 0.0 && (axis.y() < 0.0 || (axis.y() == 0.0 && axis.x() < 0.0)))) {
    axis = -axis;
  }
  // Work relative to the midpoint, so that a small cylinder far from the origin keeps its digits.
  const Eigen::Vector3d mid = 0.5 * (points[0] + points[1]);
  const Eigen::Vector3d q1 = Foot(points[0] - mid, axis);
  const Eigen::Vector3d q2 = Foot(points[1] - mid, axis);
  // The normals are ⟂ the axis by construction: the two lines lie in one plane and meet at the
  // closest points, computed as for the sphere.
  const Eigen::Vector3d w = q1 - q2;
  const double b = n1.dot(n2), d = n1.dot(w), e = n2.dot(w);
  const double sin2 = sine * sine;
  const double t = (b * e - d) / sin2;
  const double s = (e - b * d) / sin2;
  const Eigen::Vector3d center = 0.5 * ((q1 + t * n1) + (q2 + s * n2));
  const double r1 = (q1 - center).norm(), r2 = (q2 - center).norm();
  if (!(std::max(r1, r2) <= kMaxRadiusRatio * std::min(r1, r2))) return std::nullopt;
  const double radius = 0.5 * (r1 + r2);
  const Eigen::Vector3d axis_point = Foot(mid + center, axis);
  if (!axis_point.allFinite() ||
      !internal::PlausibleRadius(radius, (points[0] - points[1]).norm())) {
    return std::nullopt;
  }
  return Cylinder{axis_point, axis, radius};
}

// Levenberg–Marquardt on the geometric distances from `initial` (CylinderProblem). Needs ≥ 5
// points that are not all on one line or circle; the normals are not used. The axis keeps the
// sign of initial's.
std::optional<Cylinder> RefitCylinder(const Cylinder& initial,
                                      std::span<const Eigen::Vector3d> points,
                                      std::span<const Eigen::Vector3d>) {
  const Eigen::Vector3d a0 = initial.axis.normalized();
  if (points.size() < 5 || !initial.axis_point.allFinite() || !a0.allFinite() ||
      !(initial.radius > 0.0)) {
    return std::nullopt;
  }
  CylinderProblem problem{points, a0, {}, {}, initial.axis_point};
  internal::PerpendicularBasis(a0, &problem.b1, &problem.b2);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(5);
  x0[4] = initial.radius;
  const internal::LeastSquaresResult fit = internal::MinimizeLeastSquares(problem, x0);
  if (!fit.converged || !(fit.reciprocal_condition >= internal::kMinReciprocalCondition)) {
    return std::nullopt;
  }
  const Eigen::Vector3d axis = (a0 + fit.x[0] * problem.b1 + fit.x[1] * problem.b2).normalized();
  const Eigen::Vector3d point = initial.axis_point + fit.x[2] * problem.b1 + fit.x[3] * problem.b2;
  const Cylinder cylinder{Foot(point, axis), axis, fit.x[4]};
  if (!cylinder.axis_point.allFinite() || !cylinder.axis.allFinite() ||
      !internal::PlausibleRadius(cylinder.radius, internal::Extent(points))) {
    return std::nullopt;
  }
  return cylinder;
}

}  // namespace primesh::detect
