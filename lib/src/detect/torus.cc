// The torus (Schnabel et al. 2007 §4.1, the extension of the paper's §2.2 primitives): four
// oriented points, a geometric least-squares refit.
//
// Everything is computed in the half-plane through the axis and p (the meridian), with h the
// height of p − center along the axis and ρ its distance from the axis. There the torus is the
// part with ρ ≥ 0 of the tube circle of radius minor around (ρ, h) = (major, 0): the whole circle
// for a ring torus (minor < major), an arc ending on the axis for a spindle torus, whose inner
// "lemon" (the other side's arc crossing the axis) is not part of the documented point set.
#include <algorithm>
#include <array>
#include <cmath>

#include "Eigen/Eigenvalues"
#include "Eigen/Geometry"
#include "Eigen/SVD"
#include "least_squares.h"
#include "primesh/detect/shapes.h"
#include "probe.h"

namespace primesh::detect {
namespace {

// The normal lines of a torus all meet its axis. Four lines in general position have exactly two
// common transversals; when the 4 × 6 system of their Plücker conditions loses rank (smallest
// singular value below this fraction of the largest) they have a whole family — normals through
// one point (a sphere, or four points on one parallel circle), four coplanar normal lines (one
// meridian), parallel normals (a plane) — and the axis is not determined.
constexpr double kMinTransversalRank = 1e-6;
// The in-meridian part of a point's normal must be at least this long: a normal line meets the
// axis only if it lies in its point's meridian (exactly so for a real transversal).
constexpr double kMinInMeridian = 0.5;
// The profile circle's fit (centre and radius from 4 points and their in-meridian normal lines)
// is degenerate below this singular-value ratio: collinear profile points with parallel normals
// (a cylinder's points).
constexpr double kMinProfileRank = 1e-9;
// A candidate must reproduce its own minimal set loosely: every point within this fraction of the
// minor radius of the tube, every normal within 45° of the torus's. Only gross inconsistency is
// rejected here (four oriented points that no torus fits, the wrong one of the two transversals):
// the detector checks the minimal set against its own ε and α (§4.2), which this gate must not
// pre-empt.
constexpr double kMaxPointDeviation = 0.5;
constexpr double kMinNormalCosine = 0.7071067811865476;  // cos 45°

using internal::AxialParts;
using internal::Decompose;
using internal::NearestOnProfile;
using internal::ProfileFoot;

bool AllFinite(std::span<const Eigen::Vector3d> v) {
  return std::all_of(v.begin(), v.end(), [](const Eigen::Vector3d& x) { return x.allFinite(); });
}

Eigen::Vector3d Centroid(std::span<const Eigen::Vector3d> points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) sum += p;
  return sum / static_cast<double>(points.size());
}

// The profile of the four points about the axis through `origin` along the unit `axis`: the
// circle whose centre is (major, h0) in the meridian, from the points (Kåsa's algebraic circle,
// weighted to lengths) and the in-meridian normal lines through the centre (linear in it), eight
// equations for (major, h0, k = major² + h0² − minor²); the minor radius is then the mean
// distance of the points from the centre. Both kinds of equation are exact for a torus; the
// normal lines keep the fit determined when the points are close together on the tube and the
// points when the normals are parallel.
std::optional<Torus> FitProfile(const std::array<Eigen::Vector3d, 4>& p,
                                const std::array<Eigen::Vector3d, 4>& n,
                                const Eigen::Vector3d& origin, const Eigen::Vector3d& axis) {
  std::array<AxialParts, 4> m;
  std::array<Eigen::Vector2d, 4> q, dir;  // (ρ, h) and the in-meridian normal
  Eigen::Matrix<double, 8, 3> a;
  Eigen::Matrix<double, 8, 1> b;
  // Kåsa's residual is about 2·radius × the geometric one; the coordinates are normalised to the
  // set's extent (1), so 1/2 weighs the two kinds of equation alike for a tube of that size.
  constexpr double kKasaWeight = 0.5;
  for (int i = 0; i < 4; ++i) {
    m[i] = Decompose(origin, axis, p[i]);
    q[i] = {m[i].rho, m[i].h};
    const Eigen::Vector2d in_meridian(n[i].dot(m[i].radial), n[i].dot(axis));
    const double length = in_meridian.norm();
    if (!(length >= kMinInMeridian)) return std::nullopt;
    dir[i] = in_meridian / length;
    a.row(2 * i) << kKasaWeight * 2.0 * q[i].x(), kKasaWeight * 2.0 * q[i].y(), -kKasaWeight;
    b[2 * i] = kKasaWeight * q[i].squaredNorm();
    const Eigen::Vector2d across(-dir[i].y(), dir[i].x());
    a.row(2 * i + 1) << across.x(), across.y(), 0.0;
    b[2 * i + 1] = across.dot(q[i]);
  }
  const Eigen::JacobiSVD<Eigen::Matrix<double, 8, 3>> svd(
      a, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& sv = svd.singularValues();
  if (!(sv[2] > kMinProfileRank * sv[0])) return std::nullopt;
  const Eigen::Vector3d solution = svd.solve(b);
  const Eigen::Vector2d center(solution[0], solution[1]);
  double minor = 0.0;
  for (const Eigen::Vector2d& qi : q) minor += (qi - center).norm();
  minor /= 4.0;
  const double major = center.x();
  if (!(major > 0.0) || !(minor > 0.0) || !std::isfinite(major) || !std::isfinite(minor) ||
      !std::isfinite(center.y())) {
    return std::nullopt;
  }
  return Torus{origin + center.y() * axis, axis, major, minor};
}

// The gate: `t` reproduces every oriented point within kMaxPointDeviation and kMinNormalCosine.
bool Reproduces(const Torus& t, const std::array<Eigen::Vector3d, 4>& p,
                const std::array<Eigen::Vector3d, 4>& n) {
  for (int i = 0; i < 4; ++i) {
    const AxialParts m = Decompose(t.center, t.axis, p[i]);
    const ProfileFoot f = NearestOnProfile(t.major_radius, t.minor_radius, m.rho, m.h);
    const double cosine = std::abs(n[i].dot(f.cos_psi * m.radial + f.sin_psi * t.axis));
    if (!(std::abs(f.distance) <= kMaxPointDeviation * t.minor_radius) ||
        !(cosine >= kMinNormalCosine)) {
      return false;
    }
  }
  return true;
}

// The constructed torus from noisy oriented points inherits the noise of the transversal, which
// normal lines amplify; a few Levenberg–Marquardt steps over all seven parameters on the four
// oriented points (x as in TorusProblem) take it to the torus that fits them best. Residuals per
// point: |p − c_circle(p)| − minor, and minor · (n × normal), the normal's deviation as the
// displacement it makes at the tube's centre (the same for −n). 16 residuals, 7 parameters.
struct OrientedTorusProblem {
  const std::array<Eigen::Vector3d, 4>& p;
  const std::array<Eigen::Vector3d, 4>& n;
  Eigen::Vector3d center0, axis0, b1, b2;

  Torus At(const Eigen::VectorXd& x) const {
    const Eigen::Vector3d u = axis0 + x[3] * b1 + x[4] * b2;
    return {center0 + x.head<3>(), u.normalized(), x[5], x[6]};
  }
  bool Residuals(const Eigen::VectorXd& x, Eigen::VectorXd* r) const {
    return Evaluate(x, r, nullptr);
  }
  // Analytic: the polish runs for every torus candidate, and a numeric Jacobian's 14 extra
  // evaluations made it a tenth of a real scan's detection. With q = center + major·radial the
  // tube's centre nearest p, residual 0 is |p − q| − minor and 1–3 are minor·(n × N), N the unit
  // p − q; everything follows from ∂(p − q)/∂x.
  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    if (!(x[5] > 0.0) || !(x[6] > 0.0)) return false;
    const Eigen::Vector3d u = axis0 + x[3] * b1 + x[4] * b2;
    const double u_norm = u.norm();
    const Torus t{center0 + x.head<3>(), u / u_norm, x[5], x[6]};
    const double major = t.major_radius, minor = t.minor_radius;
    r->resize(16);
    if (jacobian) jacobian->resize(16, 7);
    for (int i = 0; i < 4; ++i) {
      const AxialParts m = Decompose(t.center, t.axis, p[i]);
      const double dr = m.rho - major;
      const double length = std::sqrt(dr * dr + m.h * m.h);
      const Eigen::Vector3d normal =
          length > 0.0 ? Eigen::Vector3d((dr * m.radial + m.h * t.axis) / length) : m.radial;
      (*r)[4 * i] = length - minor;
      r->segment<3>(4 * i + 1) = minor * n[i].cross(normal);
      if (!jacobian) continue;
      if (!(length > 0.0) || !(m.rho > 0.0)) return false;  // on the tube's centre or the axis
      // ∂radial/∂v = (I − a·aᵀ − radial·radialᵀ)/ρ =: T/ρ, with v = p − center; a tilt da ⊥ a
      // turns radial by −((v·da)·a + h·(I − radial·radialᵀ)·da)/ρ.
      const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - t.axis * t.axis.transpose() -
                                     m.radial * m.radial.transpose();
      Eigen::Matrix<double, 3, 7> d;  // ∂(p − q)/∂x
      d.leftCols<3>() = -Eigen::Matrix3d::Identity() + (major / m.rho) * across;
      const Eigen::Vector3d v = p[i] - t.center;
      for (int k = 0; k < 2; ++k) {
        const Eigen::Vector3d bk = k == 0 ? b1 : b2;
        const Eigen::Vector3d da = (bk - bk.dot(t.axis) * t.axis) / u_norm;
        const Eigen::Vector3d turn =
            -(v.dot(da) * t.axis + m.h * (da - m.radial.dot(da) * m.radial)) / m.rho;
        d.col(3 + k) = -major * turn;
      }
      d.col(5) = -m.radial;
      d.col(6).setZero();
      // ∂|p − q| = N·∂(p − q); ∂N = (I − N·Nᵀ)·∂(p − q)/|p − q|.
      const Eigen::Matrix<double, 1, 7> d_length = normal.transpose() * d;
      const Eigen::Matrix<double, 3, 7> d_normal =
          (Eigen::Matrix3d::Identity() - normal * normal.transpose()) * d / length;
      Eigen::Matrix3d cross_n;
      cross_n << 0.0, -n[i].z(), n[i].y(), n[i].z(), 0.0, -n[i].x(), -n[i].y(), n[i].x(), 0.0;
      jacobian->row(4 * i) = d_length;
      (*jacobian)(4 * i, 6) = -1.0;
      jacobian->middleRows<3>(4 * i + 1) = minor * cross_n * d_normal;
      jacobian->block<3, 1>(4 * i + 1, 6) = n[i].cross(normal);
    }
    return true;
  }
};

// ½ Σ of OrientedTorusProblem's squared residuals at `t` (nullopt for radii that are not positive).
std::optional<double> OrientedCost(const Torus& t, const std::array<Eigen::Vector3d, 4>& p,
                                   const std::array<Eigen::Vector3d, 4>& n) {
  const OrientedTorusProblem problem{p, n, t.center, t.axis, {}, {}};
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7), r;
  x[5] = t.major_radius;
  x[6] = t.minor_radius;
  if (!problem.Residuals(x, &r)) return std::nullopt;
  return 0.5 * r.squaredNorm();
}

std::optional<Torus> Polish(const Torus& start, const std::array<Eigen::Vector3d, 4>& p,
                            const std::array<Eigen::Vector3d, 4>& n) {
  OrientedTorusProblem problem{p, n, start.center, start.axis, {}, {}};
  internal::PerpendicularBasis(start.axis, &problem.b1, &problem.b2);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(7);
  x0[5] = start.major_radius;
  x0[6] = start.minor_radius;
  internal::LeastSquaresOptions options;
  options.max_iterations = 20;  // a polish: 5–15 steps from a torus's start; more is not a torus
  const internal::LeastSquaresResult fit = internal::MinimizeLeastSquares(problem, x0, options);
  // Not converging within the cap is no failure here: the best point reached is judged by
  // Reproduces.
  if (!fit.x.allFinite() || !(fit.x[5] > 0.0) || !(fit.x[6] > 0.0)) return std::nullopt;
  const Torus t = problem.At(fit.x);
  if (!t.center.allFinite() || !t.axis.allFinite()) return std::nullopt;
  return t;
}

// x = (center − center0, δ1, δ2, major, minor) with axis = normalise(axis0 + δ1·b1 + δ2·b2): see
// ConeProblem. Residual i = |p − c_circle(p)| − minor, the signed distance to the tube (exact for
// ring tori; spindle tori differ only inside the lemon, which a support does not sample).
struct TorusProblem {
  std::span<const Eigen::Vector3d> points;
  Eigen::Vector3d center0, axis0, b1, b2;

  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    const double major = x[5], minor = x[6];
    if (!(major > 0.0) || !(minor > 0.0)) return false;
    const Eigen::Vector3d u = axis0 + x[3] * b1 + x[4] * b2;
    const double u_norm = u.norm();
    const Eigen::Vector3d axis = u / u_norm;
    const Eigen::Vector3d center = center0 + x.head<3>();
    r->resize(static_cast<Eigen::Index>(points.size()));
    if (jacobian) jacobian->resize(r->size(), 7);
    for (size_t i = 0; i < points.size(); ++i) {
      const auto row = static_cast<Eigen::Index>(i);
      const AxialParts m = Decompose(center, axis, points[i]);
      const double dr = m.rho - major;
      const double length = std::sqrt(dr * dr + m.h * m.h);
      (*r)[row] = length - minor;
      if (!jacobian) continue;
      if (!(length > 0.0)) {  // on the centre circle: only the minor radius acts to first order
        jacobian->row(row) << 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, -1.0;
        continue;
      }
      // ∂/∂center = −normal; a tilt da ⊥ axis changes |p − c_circle| by h·major·(radial·da)/length
      // (the sphere, major = 0, does not care); ∂axis/∂δk = (I − axis·axisᵀ)·bk / |u|.
      const Eigen::Vector3d normal = (dr * m.radial + m.h * axis) / length;
      const double tilt = m.h * major / (length * u_norm);
      jacobian->row(row) << -normal.transpose(), tilt * m.radial.dot(b1), tilt * m.radial.dot(b2),
          -dr / length, -1.0;
    }
    return true;
  }
};

}  // namespace

double SignedDistance(const Torus& s, const Eigen::Vector3d& p) {
  return internal::Probe<Torus>(s).SignedDistance(p);
}

double Distance(const Torus& s, const Eigen::Vector3d& p) { return std::abs(SignedDistance(s, p)); }

Eigen::Vector3d NormalAt(const Torus& s, const Eigen::Vector3d& p) {
  return internal::Probe<Torus>(s).NormalAt(p);
}

// θ ∈ (−π, π] about the axis from PerpendicularBasis(axis)'s first vector, ψ ∈ (−π, π] about the
// tube from the outer equator (ψ > 0 towards +axis); seams at θ = π and at the inner equator.
// v is arc length on the surface; u is arc length on the centre circle, so that along a parallel
// at ψ it is the surface's arc length times major / (major + minor·cos ψ).
Eigen::Vector2d Parameterize(const Torus& s, const Eigen::Vector3d& p) {
  Eigen::Vector3d b1, b2;
  internal::PerpendicularBasis(s.axis, &b1, &b2);
  const AxialParts m = Decompose(s.center, s.axis, p);
  const ProfileFoot f = NearestOnProfile(s.major_radius, s.minor_radius, m.rho, m.h);
  const double theta = std::atan2(m.radial.dot(b2), m.radial.dot(b1));
  const double psi = std::atan2(f.sin_psi, f.cos_psi);
  return {s.major_radius * theta, s.minor_radius * psi};
}

// The axis is a common transversal of the four normal lines (every normal line of a torus meets
// its axis). A line (d, m) in Plücker coordinates meets the normal line (n_i, p_i × n_i) iff
// d · (p_i × n_i) + m · n_i = 0: four linear equations whose solutions form a 2D space
// span(X, Y); the lines among them satisfy the quadratic Plücker constraint d · m = 0, which gives
// the (generically two) transversals, or, for noisy normals without a real one, the line of least
// violation. For each, the points' profile in the meridian (height, distance from the axis) lies
// on the tube circle around (major, 0): FitProfile fits it, Polish refines the seven parameters on
// the four oriented points (exact data stays exact), and the first candidate, by the fit of its
// start, that still reproduces the points and normals within the gate is returned. The normals'
// signs do not matter. Computed in coordinates centred on the set and scaled to its extent.
// nullopt: wrong sizes, non-finite input or zero normals, a family of transversals
// (kMinTransversalRank), no candidate with a determined profile (kMinInMeridian,
// kMinProfileRank) that passes the gate after polishing (kMaxPointDeviation, kMinNormalCosine),
// or radii that are not positive or beyond kMaxRadiusPerExtent extents.
std::optional<Torus> FitTorus(std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Vector3d> normals) {
  if (points.size() != 4 || normals.size() != 4) return std::nullopt;
  if (!AllFinite(points) || !AllFinite(normals)) return std::nullopt;
  const double extent = internal::Extent(points);
  if (!(extent > 0.0)) return std::nullopt;
  const Eigen::Vector3d centroid = Centroid(points);
  std::array<Eigen::Vector3d, 4> p, n;
  Eigen::Matrix<double, 4, 6> plucker;
  for (int i = 0; i < 4; ++i) {
    const double length = normals[i].norm();
    if (!(length > 0.0)) return std::nullopt;
    p[i] = (points[i] - centroid) / extent;
    n[i] = normals[i] / length;
    plucker.row(i) << p[i].cross(n[i]).transpose(), n[i].transpose();
  }
  const Eigen::JacobiSVD<Eigen::Matrix<double, 4, 6>> svd(plucker, Eigen::ComputeFullV);
  const Eigen::Vector4d& sv = svd.singularValues();
  if (!(sv[3] > kMinTransversalRank * sv[0])) return std::nullopt;
  const Eigen::Matrix<double, 6, 1> x = svd.matrixV().col(4), y = svd.matrixV().col(5);
  // d · m of λ·X + μ·Y as the quadratic form (λ, μ) Q (λ, μ)ᵀ.
  Eigen::Matrix2d q;
  q(0, 0) = x.head<3>().dot(x.tail<3>());
  q(1, 1) = y.head<3>().dot(y.tail<3>());
  q(0, 1) = q(1, 0) = 0.5 * (x.head<3>().dot(y.tail<3>()) + y.head<3>().dot(x.tail<3>()));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(q);
  const Eigen::Vector2d& lambda = eigen.eigenvalues();  // ascending
  const Eigen::Matrix2d& v = eigen.eigenvectors();
  std::array<Eigen::Vector2d, 2> roots;
  int root_count = 0;
  if (lambda[0] <= 0.0 && lambda[1] >= 0.0) {
    // With Q = λ0·v0·v0ᵀ + λ1·v1·v1ᵀ, the null vectors of the form are √λ1·v0 ± √(−λ0)·v1.
    roots[0] = std::sqrt(lambda[1]) * v.col(0) + std::sqrt(-lambda[0]) * v.col(1);
    roots[1] = std::sqrt(lambda[1]) * v.col(0) - std::sqrt(-lambda[0]) * v.col(1);
    root_count = 2;
  } else {
    // Noisy normal lines may have no real transversal (a complex pair): the line of least
    // violation of d · m = 0 is the start, and the polish below finds the torus if there is one.
    roots[0] = v.col(std::abs(lambda[0]) <= std::abs(lambda[1]) ? 0 : 1);
    root_count = 1;
  }
  // The starts, best first by their oriented residuals; the first that passes the gate after
  // polishing is returned. The wrong transversal's start fits worse, and is polished (the costly
  // part) only when the better one fails.
  std::array<std::pair<double, Torus>, 2> starts;
  int start_count = 0;
  for (int k = 0; k < root_count; ++k) {
    const Eigen::Matrix<double, 6, 1> line = roots[k][0] * x + roots[k][1] * y;
    const Eigen::Vector3d d = line.head<3>(), m = line.tail<3>();
    const double d_norm = d.norm();
    if (!(d_norm > 0.0)) continue;  // a line at infinity
    const Eigen::Vector3d axis = d / d_norm;
    const Eigen::Vector3d origin = axis.cross(m / d_norm);  // the foot from the origin
    if (!origin.allFinite() || !(origin.norm() <= internal::kMaxRadiusPerExtent)) continue;
    const std::optional<Torus> start = FitProfile(p, n, origin, axis);
    if (!start) continue;
    const std::optional<double> cost = OrientedCost(*start, p, n);
    if (cost) starts[start_count++] = {*cost, *start};
  }
  if (start_count == 2 && starts[1].first < starts[0].first) std::swap(starts[0], starts[1]);
  std::optional<Torus> best;
  for (int k = 0; k < start_count && !best; ++k) {
    const std::optional<Torus> polished = Polish(starts[k].second, p, n);
    if (polished && Reproduces(*polished, p, n)) best = polished;
  }
  if (!best) return std::nullopt;
  // The axis's sign is immaterial to a torus; a canonical one (z > 0, ties broken by y, then x, as
  // FitCylinder's) makes the result, and so its Parameterize frame, independent of which
  // transversal root and which normal signs produced it.
  Eigen::Vector3d axis = best->axis;
  if (axis.z() < 0.0 ||
      (axis.z() == 0.0 && (axis.y() < 0.0 || (axis.y() == 0.0 && axis.x() < 0.0)))) {
    axis = -axis;
  }
  const Torus torus{centroid + extent * best->center, axis, extent * best->major_radius,
                    extent * best->minor_radius};
  if (!torus.center.allFinite() || !torus.axis.allFinite() ||
      !internal::PlausibleRadius(torus.major_radius, extent) ||
      !internal::PlausibleRadius(torus.minor_radius, extent)) {
    return std::nullopt;
  }
  return torus;
}

// Levenberg–Marquardt on the signed geometric distances from `initial` over (center, axis, major,
// minor), 7 parameters, so at least 7 points; the normals are not used. nullopt when the solve
// does not converge, the support does not determine the torus (a sphere-like or circle-like
// support: the reciprocal condition), a radius is not positive or beyond kMaxRadiusPerExtent
// support extents, or the centre is that far away.
std::optional<Torus> RefitTorus(const Torus& initial, std::span<const Eigen::Vector3d> points,
                                std::span<const Eigen::Vector3d>) {
  if (points.size() < 7 || !AllFinite(points) || !initial.center.allFinite() ||
      !initial.axis.allFinite() || !(initial.major_radius > 0.0) || !(initial.minor_radius > 0.0)) {
    return std::nullopt;
  }
  const double axis_norm = initial.axis.norm();
  if (!(axis_norm > 0.0)) return std::nullopt;
  TorusProblem problem{points, initial.center, initial.axis / axis_norm, {}, {}};
  internal::PerpendicularBasis(problem.axis0, &problem.b1, &problem.b2);
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(7);
  x0[5] = initial.major_radius;
  x0[6] = initial.minor_radius;
  const internal::LeastSquaresResult fit = internal::MinimizeLeastSquares(problem, x0);
  if (!fit.converged || !(fit.reciprocal_condition >= internal::kMinReciprocalCondition)) {
    return std::nullopt;
  }
  const Eigen::Vector3d u = problem.axis0 + fit.x[3] * problem.b1 + fit.x[4] * problem.b2;
  const Torus torus{initial.center + fit.x.head<3>(), u.normalized(), fit.x[5], fit.x[6]};
  const double extent = internal::Extent(points);
  if (!torus.center.allFinite() || !torus.axis.allFinite() ||
      !internal::PlausibleRadius(torus.major_radius, extent) ||
      !internal::PlausibleRadius(torus.minor_radius, extent) ||
      !((torus.center - Centroid(points)).norm() <= internal::kMaxRadiusPerExtent * extent)) {
    return std::nullopt;
  }
  return torus;
}

}  // namespace primesh::detect
