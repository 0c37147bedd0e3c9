#include "competition.h"

#include <vector>

#include "Eigen/Eigenvalues"

namespace primesh::detect::internal {
namespace {

// The total-least-squares plane of the points.
std::optional<Plane> PcaPlane(const std::vector<Eigen::Vector3d>& p) {
  if (p.size() < 3) return std::nullopt;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& x : p) mean += x;
  mean /= static_cast<double>(p.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& x : p) cov += (x - mean) * (x - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  const Eigen::Vector3d n = solver.eigenvectors().col(0).normalized();
  if (!n.allFinite()) return std::nullopt;
  return Plane{n, -n.dot(mean)};
}

// Initial guesses of simpler shapes from a detected one, in increasing degrees of freedom.
std::vector<Shape> Guesses(const Shape& shape, const std::vector<Eigen::Vector3d>& p) {
  std::vector<Shape> guesses;
  if (TypeOf(shape) != ShapeType::kPlane) {
    if (std::optional<Plane> plane = PcaPlane(p)) guesses.push_back(*plane);
  }
  if (const Torus* t = std::get_if<Torus>(&shape)) {
    double r = 0;
    for (const auto& x : p) r += (x - t->center).norm();
    guesses.push_back(Sphere{t->center, r / static_cast<double>(p.size())});
    // A torus of huge major radius bent round a straight tube: the cylinder along the tube at
    // the points' centroid.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const auto& x : p) centroid += x;
    centroid /= static_cast<double>(p.size());
    Eigen::Vector3d radial = centroid - t->center;
    radial -= radial.dot(t->axis) * t->axis;
    const Eigen::Vector3d tangent = t->axis.cross(radial).normalized();
    if (tangent.allFinite()) {
      guesses.push_back(
          Cylinder{t->center + t->major_radius * radial.normalized(), tangent, t->minor_radius});
    }
  }
  if (const Cone* c = std::get_if<Cone>(&shape)) {
    double r = 0;
    for (const auto& x : p) {
      const Eigen::Vector3d d = x - c->apex;
      r += (d - d.dot(c->axis) * c->axis).norm();
    }
    const Eigen::Vector3d foot = c->apex - c->apex.dot(c->axis) * c->axis;
    guesses.push_back(Cylinder{foot, c->axis, r / static_cast<double>(p.size())});
  }
  return guesses;
}

}  // namespace

std::vector<Shape> SimplerContenders(const Shape& shape, std::span<const uint32_t> support,
                                     const WorkingSet& points,
                                     const bool (&enabled)[kShapeTypeCount]) {
  std::vector<Eigen::Vector3d> p, n;
  p.reserve(support.size());
  n.reserve(support.size());
  for (uint32_t i : support) {
    p.push_back(points.position[i]);
    n.push_back(points.normal[i]);
  }
  const int dof = DegreesOfFreedom(TypeOf(shape));
  std::vector<Shape> contenders;
  for (const Shape& guess : Guesses(shape, p)) {
    if (!enabled[static_cast<int>(TypeOf(guess))] || DegreesOfFreedom(TypeOf(guess)) >= dof) {
      continue;
    }
    if (std::optional<Shape> refit = Refit(guess, p, n)) contenders.push_back(*refit);
  }
  return contenders;
}

std::optional<Shape> SimplerShape(const Shape& shape, std::span<const uint32_t> support,
                                  const WorkingSet& points, double ratio,
                                  const bool (&enabled)[kShapeTypeCount]) {
  for (const Shape& contender : SimplerContenders(shape, support, points, enabled)) {
    size_t supported = 0;
    for (uint32_t i : support) supported += points.Supports(contender, i);
    if (static_cast<double>(supported) >= ratio * static_cast<double>(support.size())) {
      return contender;  // the contenders come simplest first
    }
  }
  return std::nullopt;
}

}  // namespace primesh::detect::internal
