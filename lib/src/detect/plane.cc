// The plane (paper §2.2; Schnabel et al. 2007 §4.1): three points, a total-least-squares refit.
#include <algorithm>
#include <cmath>

#include "Eigen/Eigenvalues"
#include "Eigen/Geometry"
#include "least_squares.h"
#include "primesh/detect/shapes.h"

namespace primesh::detect {
namespace {

// Three points whose triangle has |e1 × e2| below this multiple of its longest edge squared
// (about the sine of its smallest angle) are collinear: the normal would be dominated by rounding
// (its error ~ ε_machine / sine), and a RANSAC candidate that thin is not worth scoring.
constexpr double kMinTriangleSine = 1e-9;
// A support whose second-largest variance is below this fraction of the largest (a strip less
// than 1e-6 of its length wide) is collinear for the refit: the rounding of the accumulated
// scatter, ~n·ε_machine of the largest variance, would decide the normal.
constexpr double kMinVarianceRatio = 1e-12;

bool AllFinite(std::span<const Eigen::Vector3d> points) {
  return std::all_of(points.begin(), points.end(),
                     [](const Eigen::Vector3d& p) { return p.allFinite(); });
}

}  // namespace

// The frame's origin is the foot of the perpendicular from the world origin, −d·normal; the
// basis vectors are perpendicular to the normal, so the origin drops out of the dot products.
Eigen::Vector2d Parameterize(const Plane& s, const Eigen::Vector3d& p) {
  Eigen::Vector3d b1, b2;
  internal::PerpendicularBasis(s.normal, &b1, &b2);
  return {b1.dot(p), b2.dot(p)};
}

// The normals are not used: the detector checks them against the candidate with its own α (the
// compatibility test of Schnabel et al. §4.1), which this function does not know.
std::optional<Plane> FitPlane(std::span<const Eigen::Vector3d> points,
                              std::span<const Eigen::Vector3d>) {
  if (points.size() != 3 || !AllFinite(points)) return std::nullopt;
  const Eigen::Vector3d e1 = points[1] - points[0];
  const Eigen::Vector3d e2 = points[2] - points[0];
  const Eigen::Vector3d cross = e1.cross(e2);
  const double longest =
      std::max({e1.squaredNorm(), e2.squaredNorm(), (points[2] - points[1]).squaredNorm()});
  const double area2 = cross.norm();
  if (!(area2 > kMinTriangleSine * longest)) return std::nullopt;  // also catches coincident
  const Eigen::Vector3d normal = cross / area2;
  // d from the centroid: its rounding error is the smallest of the three points'.
  const Eigen::Vector3d centroid = (points[0] + points[1] + points[2]) / 3.0;
  return Plane{normal, -normal.dot(centroid)};
}

// Total least squares: the plane through the centroid perpendicular to the direction of least
// variance, which minimises the sum of squared geometric distances exactly (no iteration). The
// normal keeps the side of initial's, so that a refit does not flip the candidate's frame.
std::optional<Plane> RefitPlane(const Plane& initial, std::span<const Eigen::Vector3d> points,
                                std::span<const Eigen::Vector3d>) {
  if (points.size() < 3 || !AllFinite(points)) return std::nullopt;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  // Centred second moments (two passes): accurate for a small patch far from the origin.
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = p - centroid;
    scatter.noalias() += q * q.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(scatter);
  if (eigen.info() != Eigen::Success) return std::nullopt;
  const Eigen::Vector3d& values = eigen.eigenvalues();  // ascending
  // Collinear or coincident support: the normal is free in a plane (or everywhere).
  if (!(values[1] > kMinVarianceRatio * values[2])) return std::nullopt;
  Eigen::Vector3d normal = eigen.eigenvectors().col(0).normalized();
  if (initial.normal.dot(normal) < 0.0) normal = -normal;
  if (!normal.allFinite()) return std::nullopt;
  return Plane{normal, -normal.dot(centroid)};
}

}  // namespace primesh::detect
