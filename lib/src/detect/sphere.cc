// The sphere (paper §2.2; Schnabel et al. 2007 §4.1): two oriented points, a geometric
// least-squares refit.
#include <algorithm>
#include <cmath>

#include "Eigen/Geometry"
#include "least_squares.h"
#include "primesh/detect/shapes.h"
#include "probe.h"

namespace primesh::detect {
namespace {

// Normals closer to parallel than this sine (0.0057°) leave the centre undetermined along the
// normal lines: its rounding error grows as ε_machine / sine and the radius as |p1 − p2| / sine.
constexpr double kMinNormalSine = 1e-4;
// The two points' distances to the constructed centre may differ by at most this factor. On a
// sphere the normal lines meet and the distances are equal; pairs from other surfaces (a plane
// and a cylinder, a torus) give skew lines and unequal distances. 1.5 still accepts the
// candidates of noisy normals, whose centre moves along both lines alike.
constexpr double kMaxRadiusRatio = 1.5;

struct SphereProblem {
  std::span<const Eigen::Vector3d> points;
  Eigen::Vector3d center0;  // x = (centre − center0, radius): see LeastSquaresOptions

  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    const double radius = x[3];
    if (!(radius > 0.0)) return false;
    const Eigen::Vector3d center = center0 + x.head<3>();
    r->resize(static_cast<Eigen::Index>(points.size()));
    if (jacobian) jacobian->resize(r->size(), 4);
    for (size_t i = 0; i < points.size(); ++i) {
      const Eigen::Vector3d w = points[i] - center;
      const double length = w.norm();
      const auto row = static_cast<Eigen::Index>(i);
      (*r)[row] = length - radius;
      if (jacobian) {
        const Eigen::Vector3d dir =
            length > 0.0 ? Eigen::Vector3d(w / length) : Eigen::Vector3d::Zero();
        jacobian->row(row) << -dir.transpose(), -1.0;
      }
    }
    return true;
  }
};

}  // namespace

double SignedDistance(const Sphere& s, const Eigen::Vector3d& p) {
  return internal::Probe<Sphere>(s).SignedDistance(p);
}

double Distance(const Sphere& s, const Eigen::Vector3d& p) {
  return std::abs(SignedDistance(s, p));
}

Eigen::Vector3d NormalAt(const Sphere& s, const Eigen::Vector3d& p) {
  return internal::Probe<Sphere>(s).NormalAt(p);
}

// Longitude and latitude about the world z axis through the centre: a fixed frame, independent
// of how the sphere was found. u ∈ (−π·r, π·r] (seam on the −x side), v ∈ [−π·r/2, π·r/2].
Eigen::Vector2d Parameterize(const Sphere& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d w = p - s.center;
  const double longitude = std::atan2(w.y(), w.x());
  const double latitude = std::atan2(w.z(), std::hypot(w.x(), w.y()));
  return {s.radius * longitude, s.radius * latitude};
}

// The centre is the midpoint of the shortest segment between the two normal lines, the radius
// the mean of the two points' distances to it (Schnabel et al. §4.1). The normals' signs do not
// matter: the lines are the same.
std::optional<Sphere> FitSphere(std::span<const Eigen::Vector3d> points,
                                std::span<const Eigen::Vector3d> normals) {
  if (points.size() != 2 || normals.size() != 2) return std::nullopt;
  const Eigen::Vector3d& p1 = points[0];
  const Eigen::Vector3d& p2 = points[1];
  const Eigen::Vector3d n1 = normals[0].normalized();
  const Eigen::Vector3d n2 = normals[1].normalized();
  if (!p1.allFinite() || !p2.allFinite() || !n1.allFinite() || !n2.allFinite()) {
    return std::nullopt;
  }
  // sin² from the cross product, not 1 − cos², which cancels for near-parallel normals.
  const double sin2 = n1.cross(n2).squaredNorm();
  if (!(sin2 >= kMinNormalSine * kMinNormalSine)) return std::nullopt;
  const Eigen::Vector3d w = p1 - p2;
  const double b = n1.dot(n2), d = n1.dot(w), e = n2.dot(w);
  const double t = (b * e - d) / sin2;  // p1 + t·n1 and p2 + s·n2 are the closest points
  const double s = (e - b * d) / sin2;
  const Eigen::Vector3d center = 0.5 * ((p1 + t * n1) + (p2 + s * n2));
  const double r1 = (p1 - center).norm(), r2 = (p2 - center).norm();
  if (!(std::max(r1, r2) <= kMaxRadiusRatio * std::min(r1, r2))) return std::nullopt;
  const double radius = 0.5 * (r1 + r2);
  if (!center.allFinite() || !internal::PlausibleRadius(radius, w.norm())) return std::nullopt;
  return Sphere{center, radius};
}

// Levenberg–Marquardt on the geometric distances |p − c| − r from `initial`. Needs ≥ 4 points
// (4 parameters) that are not all on one circle; the normals are not used.
std::optional<Sphere> RefitSphere(const Sphere& initial, std::span<const Eigen::Vector3d> points,
                                  std::span<const Eigen::Vector3d>) {
  if (points.size() < 4 || !initial.center.allFinite() || !(initial.radius > 0.0)) {
    return std::nullopt;
  }
  const SphereProblem problem{points, initial.center};
  Eigen::VectorXd x0(4);
  x0 << 0.0, 0.0, 0.0, initial.radius;
  const internal::LeastSquaresResult fit = internal::MinimizeLeastSquares(problem, x0);
  if (!fit.converged || !(fit.reciprocal_condition >= internal::kMinReciprocalCondition)) {
    return std::nullopt;
  }
  const Sphere sphere{initial.center + fit.x.head<3>(), fit.x[3]};
  if (!sphere.center.allFinite() ||
      !internal::PlausibleRadius(sphere.radius, internal::Extent(points))) {
    return std::nullopt;
  }
  return sphere;
}

}  // namespace primesh::detect
