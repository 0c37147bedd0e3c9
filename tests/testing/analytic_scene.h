// Ground-truth scenes made of bounded pieces of the detect shapes (planar regions with holes,
// spheres, finite cylinders, cone frusta, partial tori), each with the label of its true shape.
// Rays are intersected exactly (the torus by isolating the roots of its quartic), and surfaces can
// be sampled uniformly by area. The scanner simulators (scanner.h) cast their rays into a Scene.
//
//   Scene scene;
//   PlanarRegion wall = Rectangle({0, 0, 0}, {10, 0, 0}, {0, 0, 3});
//   AddRectangularHole(wall, 2, 1, 3, 2);                    // a window, in wall coordinates
//   scene.Add(/*label=*/0, wall);
//   scene.Add(1, CylinderSurface{.base = {5, 4, 0}, .axis = {0, 0, 1}, .radius = 0.3,
//                                .height = 3});
//   std::optional<Hit> hit = scene.Cast(origin, direction);  // nearest surface along the ray
//   detect::Shape truth = ShapeOf(scene.surfaces()[1].geometry);
//
// Units are the caller's (metres in the benchmark scenes); angles are radians.
#ifndef PRIMESH_TESTS_TESTING_ANALYTIC_SCENE_H_
#define PRIMESH_TESTS_TESTING_ANALYTIC_SCENE_H_

#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <variant>
#include <vector>

#include "Eigen/Core"
#include "primesh/detect/shapes.h"
#include "tests/testing/generators.h"

namespace primesh::testing {

// The points origin + x·e1 + y·e2 (e1, e2 orthonormal) whose (x, y) lies inside an odd number of
// `rings` (closed polygons in lengths along e1 and e2): the first ring is the outline, the others
// holes inside it. Its normal is e1 × e2.
struct PlanarRegion {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Vector3d e1 = Eigen::Vector3d::UnitX();
  Eigen::Vector3d e2 = Eigen::Vector3d::UnitY();
  std::vector<std::vector<Eigen::Vector2d>> rings = {};
};

// The whole sphere.
struct SphereSurface {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 1.0;
};

// The lateral surface of the cylinder from `base` along the unit `axis` for `height` (open ends).
struct CylinderSurface {
  Eigen::Vector3d base = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double radius = 1.0;
  double height = 1.0;
};

// The lateral surface of the cone with its apex at `apex`, opening along the unit `axis` with
// half_angle in (0, π/2), between the heights min_height < max_height along the axis from the apex
// (a frustum, e.g. a reducer or a chamfer).
struct ConeSurface {
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double half_angle = 0.5;
  double min_height = 0.0;
  double max_height = 1.0;
};

// The part of the torus (center, unit axis, major_radius > minor_radius > 0) whose major angle θ
// lies in [theta_begin, theta_begin + theta_extent] and whose minor angle ψ lies in [psi_begin,
// psi_begin + psi_extent]. θ is measured about the axis from the unit `reference` (perpendicular to
// the axis) towards axis × reference; ψ about the tube from the outer equator (ψ = 0, pointing away
// from the axis) towards +axis (ψ = π/2). A pipe elbow of 90° is theta_extent = π/2; a fillet is a
// quarter of the tube in ψ.
struct TorusSurface {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d reference = Eigen::Vector3d::UnitX();
  double major_radius = 1.0;
  double minor_radius = 0.25;
  double theta_begin = 0.0;
  double theta_extent = 2.0 * std::numbers::pi;
  double psi_begin = 0.0;
  double psi_extent = 2.0 * std::numbers::pi;
};

using SurfaceGeometry =
    std::variant<PlanarRegion, SphereSurface, CylinderSurface, ConeSurface, TorusSurface>;

struct Surface {
  int label = 0;  // the id of the true shape this surface belongs to
  SurfaceGeometry geometry = PlanarRegion{};
};

// The rectangle origin + s·u + t·v, s, t in [0, 1], for orthogonal edges u and v (any lengths); its
// coordinates are lengths along u and v from `origin`, its normal u × v (normalised).
PlanarRegion Rectangle(const Eigen::Vector3d& origin, const Eigen::Vector3d& u,
                       const Eigen::Vector3d& v);
// Adds the hole [x0, x1] × [y0, y1] (region coordinates, inside the outline, disjoint from other
// holes).
void AddRectangularHole(PlanarRegion& region, double x0, double y0, double x1, double y1);
// Adds a circular hole of `radius` around the region point (x, y), as a polygon of `segments`
// vertices inscribed in the circle.
void AddCircularHole(PlanarRegion& region, double x, double y, double radius, int segments = 128);
// The disc of `radius` around `center` with the unit `normal`, as an inscribed polygon.
PlanarRegion Disc(const Eigen::Vector3d& center, const Eigen::Vector3d& normal, double radius,
                  int segments = 128);

// The detect shape the surface lies on, with detect's conventions (unit normal and axes, the
// cylinder's axis_point the foot of the perpendicular from the origin, the cone's axis into it).
detect::Shape ShapeOf(const SurfaceGeometry& geometry);
// The bounded surface's area (a planar region's outline minus its holes).
double Area(const SurfaceGeometry& geometry);
// The geometric unit normal at a point p on the surface: e1 × e2 for a planar region, away from
// the centre / axis / tube circle for the others.
Eigen::Vector3d GeometricNormal(const SurfaceGeometry& geometry, const Eigen::Vector3d& p);

// The nearest intersection of a ray with a scene.
struct Hit {
  double t = 0.0;                                    // distance along the unit direction
  int surface = -1;                                  // index into Scene::surfaces()
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // geometric unit normal at the hit
};

class Scene {
 public:
  // Adds a surface and returns its index.
  int Add(int label, SurfaceGeometry geometry);
  const std::vector<Surface>& surfaces() const { return surfaces_; }

  // The nearest hit with t in (t_min, t_max] of origin + t·direction (direction of unit length),
  // accurate to about 1e-12 of the scene's extent; nullopt if the ray hits nothing.
  std::optional<Hit> Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                          double t_min = 0.0,
                          double t_max = std::numeric_limits<double>::infinity()) const;

 private:
  struct Bound {
    Eigen::Vector3d center;
    double radius;
  };
  std::vector<Surface> surfaces_;
  std::vector<Bound> bounds_;  // a sphere around each surface, to skip it cheaply
};

// `count` points uniform by area on the surface, with its geometric normals, true σ 0 and its
// label.
LabeledCloud SampleSurface(const Surface& surface, size_t count, uint64_t seed);
// About `count` points on all of the scene's surfaces, shared out by area (every surface, also
// those a scanner could not see).
LabeledCloud SampleScene(const Scene& scene, size_t count, uint64_t seed);

}  // namespace primesh::testing

#endif  // PRIMESH_TESTS_TESTING_ANALYTIC_SCENE_H_
