#include "tests/testing/analytic_scene.h"

#include <cmath>
#include <numbers>

#include "primesh/core/random.h"
#include "tests/testing/ray_intersection.h"

namespace primesh::testing {
namespace {

constexpr double kPi = std::numbers::pi;

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

// An orthonormal pair perpendicular to the unit vector n.
std::pair<Eigen::Vector3d, Eigen::Vector3d> Frame(const Eigen::Vector3d& n) {
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d a = n.cross(helper).normalized();
  return {a, n.cross(a)};
}

std::vector<Eigen::Vector2d> CircleRing(double x, double y, double radius, int segments) {
  std::vector<Eigen::Vector2d> ring;
  for (int i = 0; i < segments; ++i) {
    const double phi = 2.0 * kPi * i / segments;
    ring.emplace_back(x + radius * std::cos(phi), y + radius * std::sin(phi));
  }
  return ring;
}

double SignedArea(const std::vector<Eigen::Vector2d>& ring) {
  double twice = 0.0;
  for (size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    twice += ring[j].x() * ring[i].y() - ring[i].x() * ring[j].y();
  }
  return 0.5 * twice;
}

// Flips a cylinder's axis to FitCylinder's canonical sign (z > 0, then y > 0, then x > 0).
Eigen::Vector3d CanonicalAxis(const Eigen::Vector3d& a) {
  const bool flip = a.z() < 0.0 || (a.z() == 0.0 && (a.y() < 0.0 || (a.y() == 0.0 && a.x() < 0.0)));
  return flip ? Eigen::Vector3d(-a) : a;
}

void Push(LabeledCloud& c, int label, const Eigen::Vector3d& p, const Eigen::Vector3d& n) {
  c.cloud.positions.push_back(p.cast<float>());
  c.true_normals.push_back(n.cast<float>());
  c.true_sigma.push_back(0.0f);
  c.label.push_back(label);
  c.is_outlier.push_back(0);
}

Eigen::Vector3d SamplePoint(const PlanarRegion& g, RandomStream& rng) {
  Eigen::AlignedBox2d box;
  for (const Eigen::Vector2d& v : g.rings.front()) box.extend(v);
  while (true) {
    const Eigen::Vector2d xy =
        box.min() +
        Eigen::Vector2d(rng.UniformDouble(), rng.UniformDouble()).cwiseProduct(box.sizes());
    if (Contains(g, xy)) return g.origin + xy.x() * g.e1 + xy.y() * g.e2;
  }
}

Eigen::Vector3d SamplePoint(const SphereSurface& g, RandomStream& rng) {
  const Eigen::Vector3d n = Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized();
  return g.center + g.radius * n;
}

Eigen::Vector3d SamplePoint(const CylinderSurface& g, RandomStream& rng) {
  const auto [e1, e2] = Frame(g.axis);
  const double phi = 2.0 * kPi * rng.UniformDouble();
  const double h = g.height * rng.UniformDouble();
  return g.base + h * g.axis + g.radius * (std::cos(phi) * e1 + std::sin(phi) * e2);
}

Eigen::Vector3d SamplePoint(const ConeSurface& g, RandomStream& rng) {
  const auto [e1, e2] = Frame(g.axis);
  // The area element grows with the height: h² is uniform.
  const double lo2 = g.min_height * g.min_height, hi2 = g.max_height * g.max_height;
  const double h = std::sqrt(lo2 + (hi2 - lo2) * rng.UniformDouble());
  const double phi = 2.0 * kPi * rng.UniformDouble();
  const Eigen::Vector3d radial = std::cos(phi) * e1 + std::sin(phi) * e2;
  return g.apex + h * g.axis + h * std::tan(g.half_angle) * radial;
}

Eigen::Vector3d SamplePoint(const TorusSurface& g, RandomStream& rng) {
  const Eigen::Vector3d e2 = g.axis.cross(g.reference);
  const double big = g.major_radius, small = g.minor_radius;
  while (true) {
    const double theta = g.theta_begin + g.theta_extent * rng.UniformDouble();
    const double psi = g.psi_begin + g.psi_extent * rng.UniformDouble();
    // The area element is ∝ the distance from the axis: rejection.
    if (rng.UniformDouble() * (big + small) >= big + small * std::cos(psi)) continue;
    const Eigen::Vector3d radial = std::cos(theta) * g.reference + std::sin(theta) * e2;
    return g.center + (big + small * std::cos(psi)) * radial + small * std::sin(psi) * g.axis;
  }
}

}  // namespace

PlanarRegion Rectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                       const Eigen::Vector3d& v) {
  const double w = u.norm(), h = v.norm();
  return {.origin = origin, .e1 = u / w, .e2 = v / h, .rings = {{{0, 0}, {w, 0}, {w, h}, {0, h}}}};
}

void AddRectangularHole(PlanarRegion& region, double x0, double y0, double x1, double y1) {
  region.rings.push_back({{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}});
}

void AddCircularHole(PlanarRegion& region, double x, double y, double radius, int segments) {
  region.rings.push_back(CircleRing(x, y, radius, segments));
}

PlanarRegion Disc(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double radius,
                  int segments) {
  const auto [e1, e2] = Frame(normal.normalized());
  return {.origin = center, .e1 = e1, .e2 = e2, .rings = {CircleRing(0, 0, radius, segments)}};
}

detect::Shape ShapeOf(const SurfaceGeometry& geometry) {
  return std::visit(
      Overloaded{
          [](const PlanarRegion& g) -> detect::Shape {
            const Eigen::Vector3d n = g.e1.cross(g.e2).normalized();
            return detect::Plane{n, -n.dot(g.origin)};
          },
          [](const SphereSurface& g) -> detect::Shape {
            return detect::Sphere{g.center, g.radius};
          },
          [](const CylinderSurface& g) -> detect::Shape {
            const Eigen::Vector3d a = CanonicalAxis(g.axis.normalized());
            return detect::Cylinder{g.base - g.base.dot(a) * a, a, g.radius};
          },
          [](const ConeSurface& g) -> detect::Shape {
            return detect::Cone{g.apex, g.axis.normalized(), g.half_angle};
          },
          [](const TorusSurface& g) -> detect::Shape {
            return detect::Torus{g.center, g.axis.normalized(), g.major_radius, g.minor_radius};
          },
      },
      geometry);
}

double Area(const SurfaceGeometry& geometry) {
  return std::visit(Overloaded{
                        [](const PlanarRegion& g) {
                          double area = std::abs(SignedArea(g.rings.front()));
                          for (size_t i = 1; i < g.rings.size(); ++i)
                            area -= std::abs(SignedArea(g.rings[i]));
                          return area;
                        },
                        [](const SphereSurface& g) { return 4.0 * kPi * g.radius * g.radius; },
                        [](const CylinderSurface& g) { return 2.0 * kPi * g.radius * g.height; },
                        [](const ConeSurface& g) {
                          return kPi * std::tan(g.half_angle) / std::cos(g.half_angle) *
                                 (g.max_height * g.max_height - g.min_height * g.min_height);
                        },
                        [](const TorusSurface& g) {
                          return g.theta_extent * g.minor_radius *
                                 (g.major_radius * g.psi_extent +
                                  g.minor_radius * (std::sin(g.psi_begin + g.psi_extent) -
                                                    std::sin(g.psi_begin)));
                        },
                    },
                    geometry);
}

Eigen::Vector3d GeometricNormal(const SurfaceGeometry& geometry, const Eigen::Vector3d& p) {
  return std::visit(
      Overloaded{
          [](const PlanarRegion& g) -> Eigen::Vector3d { return g.e1.cross(g.e2).normalized(); },
          [&](const SphereSurface& g) -> Eigen::Vector3d { return (p - g.center).normalized(); },
          [&](const CylinderSurface& g) -> Eigen::Vector3d {
            const Eigen::Vector3d w = p - g.base;
            return (w - w.dot(g.axis) * g.axis).normalized();
          },
          [&](const ConeSurface& g) -> Eigen::Vector3d {
            const Eigen::Vector3d w = p - g.apex;
            const Eigen::Vector3d radial = (w - w.dot(g.axis) * g.axis).normalized();
            return std::cos(g.half_angle) * radial - std::sin(g.half_angle) * g.axis;
          },
          [&](const TorusSurface& g) -> Eigen::Vector3d {
            const Eigen::Vector3d w = p - g.center;
            const Eigen::Vector3d radial = (w - w.dot(g.axis) * g.axis).normalized();
            return (w - g.major_radius * radial).normalized();
          },
      },
      geometry);
}

int Scene::Add(int label, SurfaceGeometry geometry) {
  const Bound bound = std::visit(
      Overloaded{
          [](const PlanarRegion& g) {
            Eigen::AlignedBox2d box;
            for (const Eigen::Vector2d& v : g.rings.front()) box.extend(v);
            const Eigen::Vector2d c = box.center();
            double radius = 0.0;
            for (const Eigen::Vector2d& v : g.rings.front())
              radius = std::max(radius, (v - c).norm());
            return Bound{g.origin + c.x() * g.e1 + c.y() * g.e2, radius};
          },
          [](const SphereSurface& g) {
            return Bound{g.center, g.radius};
          },
          [](const CylinderSurface& g) {
            return Bound{g.base + 0.5 * g.height * g.axis, std::hypot(g.radius, 0.5 * g.height)};
          },
          [](const ConeSurface& g) {
            const double mid = 0.5 * (g.min_height + g.max_height);
            return Bound{g.apex + mid * g.axis, std::hypot(0.5 * (g.max_height - g.min_height),
                                                           g.max_height * std::tan(g.half_angle))};
          },
          [](const TorusSurface& g) {
            return Bound{g.center, g.major_radius + g.minor_radius};
          },
      },
      geometry);
  surfaces_.push_back({label, std::move(geometry)});
  // A little slack so that rounding never culls a surface point.
  bounds_.push_back({bound.center, bound.radius * (1.0 + 1e-9) + 1e-12});
  return static_cast<int>(surfaces_.size()) - 1;
}

std::optional<Hit> Scene::Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                               double t_min, double t_max) const {
  std::optional<Hit> best;
  double t_best = t_max;
  for (size_t i = 0; i < surfaces_.size(); ++i) {
    const Eigen::Vector3d w = bounds_[i].center - origin;
    const double t_center = w.dot(direction);
    const double radius = bounds_[i].radius;
    if (t_center + radius <= t_min || t_center - radius > t_best) continue;
    if ((w - t_center * direction).squaredNorm() > radius * radius) continue;
    const Eigen::Vector3d near = origin + t_center * direction;
    const std::optional<double> s = std::visit(
        [&](const auto& g) {
          return FirstHit(g, near, direction, t_min - t_center, t_best - t_center);
        },
        surfaces_[i].geometry);
    if (!s) continue;
    t_best = t_center + *s;
    best = Hit{.t = t_best, .surface = static_cast<int>(i), .normal = Eigen::Vector3d::Zero()};
  }
  if (best) {
    best->normal = GeometricNormal(surfaces_[best->surface].geometry, origin + best->t * direction);
  }
  return best;
}

LabeledCloud SampleSurface(const Surface& surface, size_t count, uint64_t seed) {
  RandomStream rng(seed, "testing.surface");
  LabeledCloud c;
  for (size_t i = 0; i < count; ++i) {
    const Eigen::Vector3d p =
        std::visit([&](const auto& g) { return SamplePoint(g, rng); }, surface.geometry);
    Push(c, surface.label, p, GeometricNormal(surface.geometry, p));
  }
  return c;
}

LabeledCloud SampleScene(const Scene& scene, size_t count, uint64_t seed) {
  double total = 0.0;
  for (const Surface& s : scene.surfaces()) total += Area(s.geometry);
  LabeledCloud c;
  for (size_t i = 0; i < scene.surfaces().size(); ++i) {
    const Surface& s = scene.surfaces()[i];
    const auto n = static_cast<size_t>(std::llround(count * Area(s.geometry) / total));
    c.Append(SampleSurface(s, n, seed * 1000 + i));
  }
  return c;
}

}  // namespace primesh::testing
