#include "competition.h"

#include <algorithm>
#include <iterator>
#include <vector>

#include "Eigen/Eigenvalues"
#include "primesh/core/random.h"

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

// The index of the plane nearest to `x` among `planes` (not empty).
size_t Nearest(const std::vector<Plane>& planes, const Eigen::Vector3d& x) {
  size_t best = 0;
  for (size_t q = 1; q < planes.size(); ++q) {
    if (Distance(planes[q], x) < Distance(planes[best], x)) best = q;
  }
  return best;
}

// Least-squares steps of ExplainingPlanes' planes on the points nearest to each.
constexpr int kRefitSteps = 2;

// Initial guesses of simpler shapes from a detected one, in increasing degrees of freedom (the
// caller refits each).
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
    // A torus whose points hug a straight slope of its tube is a cone round its axis: the line
    // ρ = a + b·h through the points' heights and radii gives the cone.
    double sh = 0, sr = 0, shh = 0, shr = 0;
    for (const auto& x : p) {
      const Eigen::Vector3d d = x - t->center;
      const double h = d.dot(t->axis), rho = (d - h * t->axis).norm();
      sh += h, sr += rho, shh += h * h, shr += h * rho;
    }
    const double m = static_cast<double>(p.size());
    const double var = shh - sh * sh / m;
    if (var > 0.0) {
      const double b = (shr - sh * sr / m) / var, a = (sr - b * sh) / m;
      if (std::abs(b) > 1e-3 && std::abs(b) < 1e3) {
        guesses.push_back(Cone{t->center - (a / b) * t->axis, b > 0 ? t->axis : -t->axis,
                               std::atan(std::abs(b))});
      }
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

bool SupportsShare(const Shape& shape, std::span<const uint32_t> support, const WorkingSet& points,
                   double ratio) {
  const Probe<Shape> probe(shape);
  size_t supported = 0;
  for (uint32_t i : support) supported += points.Supports(probe, i);
  return static_cast<double>(supported) >= ratio * static_cast<double>(support.size());
}

std::optional<Shape> SimplerShape(const Shape& shape, std::span<const uint32_t> support,
                                  const WorkingSet& points, double ratio,
                                  const bool (&enabled)[kShapeTypeCount]) {
  for (const Shape& contender : SimplerContenders(shape, support, points, enabled)) {
    // The contenders come simplest first.
    if (SupportsShare(contender, support, points, ratio)) return contender;
  }
  return std::nullopt;
}

std::optional<Shape> CylinderRoundAxis(const Torus& torus, std::span<const uint32_t> support,
                                       const WorkingSet& points) {
  if (support.empty()) return std::nullopt;
  std::vector<Eigen::Vector3d> p, n;
  double radius = 0.0;
  for (uint32_t i : support) {
    p.push_back(points.position[i]);
    n.push_back(points.normal[i]);
    const Eigen::Vector3d d = points.position[i] - torus.center;
    radius += (d - d.dot(torus.axis) * torus.axis).norm();
  }
  return Refit(Cylinder{torus.center, torus.axis, radius / static_cast<double>(support.size())}, p,
               n);
}

std::vector<Plane> ExplainingPlanes(const Shape& shape, std::span<const uint32_t> support,
                                    const WorkingSet& points, const PlanesTest& test,
                                    uint64_t seed) {
  std::vector<uint32_t> rest(support.begin(), support.end());
  const double needed = test.ratio * static_cast<double>(support.size());
  RandomStream rng(seed, "detect.planes");
  auto supported_by = [&](const Plane& plane) {
    std::vector<uint32_t> in;
    for (uint32_t i : rest) {
      if (points.Supports(plane, i)) in.push_back(i);
    }
    return in;
  };
  // A plane's score as in the search: a bevel across an edge supports as many points as a face,
  // but runs through them at an angle.
  auto score = [&](const Plane& plane, const std::vector<uint32_t>& in) {
    double sum = 0.0;
    for (uint32_t j : in) sum += points.SupportWeight(plane, j);
    return sum;
  };
  std::vector<Plane> planes;
  std::vector<uint32_t> explained;
  while (static_cast<int>(planes.size()) < test.max_planes && !rest.empty() &&
         static_cast<double>(explained.size()) < needed) {
    std::vector<uint32_t> best;
    double best_score = 0.0;
    for (int t = 0; t < test.trials; ++t) {
      const uint32_t i = rest[rng.UniformIndex(rest.size())];
      const Eigen::Vector3d& n = points.normal[i];
      Plane plane{n, -n.dot(points.position[i])};
      std::vector<uint32_t> in = supported_by(plane);
      // One least-squares step: a single point's normal is as noisy as the data.
      std::vector<Eigen::Vector3d> p;
      for (uint32_t j : in) p.push_back(points.position[j]);
      if (std::optional<Plane> refit = PcaPlane(p)) {
        std::vector<uint32_t> refit_in = supported_by(*refit);
        if (score(*refit, refit_in) > score(plane, in)) {
          in = std::move(refit_in);
          plane = *refit;
        }
      }
      if (const double sc = score(plane, in); sc > best_score) {
        best_score = sc;
        best = std::move(in);
      }
    }
    if (best.empty()) break;
    std::vector<Eigen::Vector3d> p;
    for (uint32_t j : best) p.push_back(points.position[j]);
    const std::optional<Plane> plane = PcaPlane(p);
    if (!plane) break;
    planes.push_back(*plane);
    explained.insert(explained.end(), best.begin(), best.end());
    std::vector<uint32_t> left;
    std::set_difference(rest.begin(), rest.end(), best.begin(), best.end(),
                        std::back_inserter(left));
    rest = std::move(left);
  }
  if (static_cast<double>(explained.size()) < needed) return {};
  // Each point against its nearest plane: a blurred edge's points are the nearer face's, whichever
  // plane took them first.
  double planes_squared = 0.0, shape_squared = 0.0;
  double planes_sine = 0.0, shape_sine = 0.0;  // squared sines of the normals' angles
  for (uint32_t j : explained) {
    const Eigen::Vector3d& x = points.position[j];
    const Plane* nearest = &planes[Nearest(planes, x)];
    const double dp = Distance(*nearest, x), ds = Distance(shape, x);
    planes_squared += dp * dp;
    shape_squared += ds * ds;
    const double cp = points.normal[j].dot(nearest->normal);
    const double cs = points.normal[j].dot(NormalAt(shape, x));
    planes_sine += 1.0 - cp * cp;
    shape_sine += 1.0 - cs * cs;
  }
  auto within = [&](double fit_margin, double normal_margin) {
    return planes_squared <= fit_margin * shape_squared &&
           planes_sine <= normal_margin * shape_sine;
  };
  if (!within(test.fit_margin, test.normal_margin) &&
      !within(test.close_fit_margin, test.close_normal_margin)) {
    return {};
  }
  // Refitted on the points nearest to each (k-planes steps): a plane sampled first also took the
  // blurred band of its neighbour face, which tilts its least-squares fit towards it.
  for (int step = 0; step < kRefitSteps; ++step) {
    std::vector<std::vector<Eigen::Vector3d>> nearest_points(planes.size());
    for (uint32_t j : explained) {
      const Eigen::Vector3d& x = points.position[j];
      nearest_points[Nearest(planes, x)].push_back(x);
    }
    for (size_t q = 0; q < planes.size(); ++q) {
      if (std::optional<Plane> refit = PcaPlane(nearest_points[q])) planes[q] = *refit;
    }
  }
  return planes;
}

}  // namespace primesh::detect::internal
