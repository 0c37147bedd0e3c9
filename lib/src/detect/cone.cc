// The cone (Schnabel et al. 2007 §4.1, the extension of the paper's §2.2 primitives): three
// oriented points, a geometric least-squares refit.
//
// Everything is computed in the half-plane through the axis and p, where the cone is the ray from
// the apex at half_angle α from the axis: with h the height of p − apex along the axis and ρ its
// distance from the axis, the ray's direction is (ρ, h) = (sin α, cos α) and its outward normal
// (cos α, −sin α).
#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "Eigen/Geometry"
#include "least_squares.h"
#include "primesh/detect/shapes.h"
#include "probe.h"

namespace primesh::detect {
namespace {

constexpr double kDegree = std::numbers::pi / 180.0;
// Minimal-set cones narrower than 1° are cylinders for any support a scan can give (the radius
// changes by under 2 % over a length of the radius) and their apex runs off along the axis; wider
// than 89° they are planes with a dimple. The cylinder and the plane describe both better.
constexpr double kMinFitHalfAngle = 1.0 * kDegree;
constexpr double kMaxFitHalfAngle = 89.0 * kDegree;
// The three tangent planes meet in one point only if their unit normals span space: below this
// volume |n1 · (n2 × n3)| they (nearly) share a direction — points of one plane, of one cylinder,
// or on one generator — and the apex is rounding amplified by 1 / volume.
constexpr double kMinNormalVolume = 1e-6;
// A minimal-set point closer to the constructed apex than this fraction of the set's extent has no
// direction from it (and a point at the apex is no evidence for the opening).
constexpr double kMinApexDistance = 1e-9;
// The three directions from the apex, as points on the unit sphere, must span a triangle at least
// this large (|(d2 − d1) × (d3 − d1)|) for the circle through them, whose axis is the cone's, to be
// more than rounding.
constexpr double kMinDirectionArea = 1e-12;

bool AllFinite(std::span<const Eigen::Vector3d> v) {
  return std::all_of(v.begin(), v.end(), [](const Eigen::Vector3d& x) { return x.allFinite(); });
}

Eigen::Vector3d Centroid(std::span<const Eigen::Vector3d> points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  return sum / static_cast<double>(points.size());
}

// x = (apex − apex0, δ1, δ2, α) with axis = normalise(axis0 + δ1·b1 + δ2·b2): offsets from the
// initial cone (see LeastSquaresOptions) and a minimal, singularity-free parameterisation of the
// axis near axis0. Residual i is the signed distance to the nappe (to the apex behind it).
struct ConeProblem {
  std::span<const Eigen::Vector3d> points;
  Eigen::Vector3d apex0, axis0, b1, b2;

  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    const double alpha = x[5];
    if (!(alpha > 0.0 && alpha < 0.5 * std::numbers::pi)) return false;
    const Eigen::Vector3d u = axis0 + x[3] * b1 + x[4] * b2;
    const double u_norm = u.norm();
    const Cone cone{apex0 + x.head<3>(), u / u_norm, alpha};
    const double sin_a = std::sin(alpha), cos_a = std::cos(alpha);
    r->resize(static_cast<Eigen::Index>(points.size()));
    if (jacobian) jacobian->resize(r->size(), 6);
    for (size_t i = 0; i < points.size(); ++i) {
      const auto row = static_cast<Eigen::Index>(i);
      const internal::AxialParts q = internal::Decompose(cone.apex, cone.axis, points[i]);
      const double t = q.rho * sin_a + q.h * cos_a;  // position along the generator
      if (t >= 0.0) {
        (*r)[row] = q.rho * cos_a - q.h * sin_a;
        if (jacobian) {
          // ∂/∂apex = −normal; ∂/∂α = −t; a tilt da ⊥ axis moves the residual by −t·radial·da,
          // and ∂axis/∂δk = (I − axis·axisᵀ)·bk / |u| (radial ⊥ axis drops the projection).
          const Eigen::Vector3d normal = cos_a * q.radial - sin_a * cone.axis;
          jacobian->row(row) << -normal.transpose(), -t * q.radial.dot(b1) / u_norm,
              -t * q.radial.dot(b2) / u_norm, -t;
        }
      } else {
        // Behind the apex the nearest point is the apex itself; the residual stays continuous
        // (at t = 0, ρ·cos α − h·sin α equals |p − apex|).
        const Eigen::Vector3d v = points[i] - cone.apex;
        const double length = v.norm();
        (*r)[row] = length;
        if (jacobian) {
          const Eigen::Vector3d dir =
              length > 0.0 ? Eigen::Vector3d(v / length) : Eigen::Vector3d::Zero();
          jacobian->row(row) << -dir.transpose(), 0.0, 0.0, 0.0;
        }
      }
    }
    return true;
  }
};

}  // namespace

double SignedDistance(const Cone& s, const Eigen::Vector3d& p) {
  return internal::Probe<Cone>(s).SignedDistance(p);
}

double Distance(const Cone& s, const Eigen::Vector3d& p) { return std::abs(SignedDistance(s, p)); }

Eigen::Vector3d NormalAt(const Cone& s, const Eigen::Vector3d& p) {
  return internal::Probe<Cone>(s).NormalAt(p);
}

// The cone developed into the plane (it is developable: an exact isometry away from the seam).
// The projection of p lies at distance ℓ from the apex along the generator at angle φ ∈ (−π, π]
// about the axis, measured from PerpendicularBasis(axis)'s first vector; the development puts it
// at polar angle β = φ·sin α and radius ℓ: (u, v) = ℓ·(sin β, cos β). To first order in φ this
// is shapes.h's (ℓ·φ·sin α, ℓ); the exact form keeps the bitmap cells square at every φ rather
// than sheared by φ·sin α. The seam is the generator at φ = π (the −b1 side).
Eigen::Vector2d Parameterize(const Cone& s, const Eigen::Vector3d& p) {
  Eigen::Vector3d b1, b2;
  internal::PerpendicularBasis(s.axis, &b1, &b2);
  const internal::AxialParts q = internal::Decompose(s.apex, s.axis, p);
  const double sin_a = std::sin(s.half_angle);
  const double along = std::max(0.0, q.rho * sin_a + q.h * std::cos(s.half_angle));
  const double phi = std::atan2(q.radial.dot(b2), q.radial.dot(b1));
  const double beta = phi * sin_a;
  return {along * std::sin(beta), along * std::cos(beta)};
}

// Schnabel et al. §4.1: the apex is the common point of the three tangent planes; seen from it,
// the points' unit directions d_i lie on a circle of the unit sphere whose axis is the cone's, so
// the axis is the normal of the plane through apex + d_i and the half angle the angle between the
// axis and the d_i (equal for the three; their mean absorbs rounding). The axis is turned into the
// cone (towards the d_i). The normals' signs do not matter: the tangent planes are the same.
// nullopt: wrong sizes, non-finite input, tangent planes without one common point, a point at the
// apex, directions without a circle, or a half angle outside (1°, 89°) (see the constants above).
std::optional<Cone> FitCone(std::span<const Eigen::Vector3d> points,
                            std::span<const Eigen::Vector3d> normals) {
  if (points.size() != 3 || normals.size() != 3) return std::nullopt;
  if (!AllFinite(points) || !AllFinite(normals)) return std::nullopt;
  const double extent = internal::Extent(points);
  if (!(extent > 0.0)) return std::nullopt;
  // In coordinates about the centroid, so that a small cone far from the origin loses nothing to
  // the cancellation of n · p.
  const Eigen::Vector3d centroid = Centroid(points);
  Eigen::Matrix3d n;
  Eigen::Vector3d b;
  for (int i = 0; i < 3; ++i) {
    const double length = normals[i].norm();
    if (!(length > 0.0)) return std::nullopt;
    n.row(i) = normals[i].transpose() / length;
    b[i] = n.row(i).dot(points[i] - centroid);
  }
  const double volume = n.determinant();
  if (!(std::abs(volume) >= kMinNormalVolume)) return std::nullopt;
  const Eigen::Vector3d apex_local = n.partialPivLu().solve(b);
  const Eigen::Vector3d apex = centroid + apex_local;
  if (!apex.allFinite() || !(apex_local.norm() <= internal::kMaxRadiusPerExtent * extent)) {
    return std::nullopt;
  }
  std::array<Eigen::Vector3d, 3> d;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d v = (points[i] - centroid) - apex_local;
    const double length = v.norm();
    if (!(length > kMinApexDistance * extent)) return std::nullopt;
    d[i] = v / length;
  }
  Eigen::Vector3d axis = (d[1] - d[0]).cross(d[2] - d[0]);
  const double area = axis.norm();
  if (!(area > kMinDirectionArea)) return std::nullopt;
  axis /= area;
  if (axis.dot(d[0] + d[1] + d[2]) < 0.0) axis = -axis;
  // atan2 of |d × axis| and d · axis keeps full precision for narrow cones, where acos does not.
  double half_angle = 0.0;
  for (const Eigen::Vector3d& di : d) half_angle += std::atan2(di.cross(axis).norm(), di.dot(axis));
  half_angle /= 3.0;
  if (!(half_angle > kMinFitHalfAngle && half_angle < kMaxFitHalfAngle)) return std::nullopt;
  return Cone{apex, axis, half_angle};
}

// Levenberg–Marquardt on the signed geometric distances from `initial` over (apex, axis, half
// angle), 6 parameters, so at least 6 points; the normals are not used. nullopt when the solve
// does not converge, the support does not determine the cone (points on one circle or one
// generator: the reciprocal condition), or the result leaves (0, π/2) or puts the apex beyond
// kMaxRadiusPerExtent support extents (a cylinder seen as a cone).
std::optional<Cone> RefitCone(const Cone& initial, std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Vector3d>) {
  if (points.size() < 6 || !AllFinite(points) || !initial.apex.allFinite() ||
      !initial.axis.allFinite() || !(initial.half_angle > 0.0) ||
      !(initial.half_angle < 0.5 * std::numbers::pi)) {
    return std::nullopt;
  }
  const double axis_norm = initial.axis.norm();
  if (!(axis_norm > 0.0)) return std::nullopt;
  ConeProblem problem{points, initial.apex, initial.axis / axis_norm, {}, {}};
  internal::PerpendicularBasis(problem.axis0, &problem.b1, &problem.b2);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(6);
  x0[5] = initial.half_angle;
  const internal::LeastSquaresResult fit = internal::MinimizeLeastSquares(problem, x0);
  if (!fit.converged || !(fit.reciprocal_condition >= internal::kMinReciprocalCondition)) {
    return std::nullopt;
  }
  const Eigen::Vector3d u = problem.axis0 + fit.x[3] * problem.b1 + fit.x[4] * problem.b2;
  const Cone cone{initial.apex + fit.x.head<3>(), u.normalized(), fit.x[5]};
  const double extent = internal::Extent(points);
  if (!cone.apex.allFinite() || !cone.axis.allFinite() || !(cone.half_angle > 0.0) ||
      !(cone.half_angle < 0.5 * std::numbers::pi) ||
      !((cone.apex - Centroid(points)).norm() <= internal::kMaxRadiusPerExtent * extent)) {
    return std::nullopt;
  }
  return cone;
}

}  // namespace primesh::detect
