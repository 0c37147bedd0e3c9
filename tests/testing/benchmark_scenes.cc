#include "tests/testing/benchmark_scenes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tests/testing/scanner.h"

namespace primesh::testing {
namespace {

using V = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

// Collects surfaces and their true shapes, one label per surface, labels 0, 1, 2, ….
class SceneBuilder {
 public:
  void Add(std::string name, SurfaceGeometry geometry) {
    const int label = static_cast<int>(shapes_.size());
    shapes_.push_back({label, ShapeOf(geometry), std::move(name)});
    scene_.Add(label, std::move(geometry));
  }

  // The faces of the box [lo, hi], normals outward; the bottom only when asked (furniture stands
  // on the floor).
  void AddBox(const std::string& name, const V& lo, const V& hi, bool with_bottom) {
    const V s = hi - lo;
    const V dx(s.x(), 0, 0), dy(0, s.y(), 0), dz(0, 0, s.z());
    Add(name + "_top", Rectangle({lo.x(), lo.y(), hi.z()}, dx, dy));
    if (with_bottom) Add(name + "_bottom", Rectangle(lo, dy, dx));
    Add(name + "_front", Rectangle(lo, dx, dz));                        // −y
    Add(name + "_back", Rectangle({lo.x(), hi.y(), lo.z()}, dz, dx));   // +y
    Add(name + "_left", Rectangle(lo, dz, dy));                         // −x
    Add(name + "_right", Rectangle({hi.x(), lo.y(), lo.z()}, dy, dz));  // +x
  }

  const Scene& scene() const { return scene_; }

  BenchmarkScene Finish(std::string name, LabeledCloud points, Sensor sensor) {
    return {std::move(name), std::move(points), std::move(shapes_), std::move(scene_),
            std::move(sensor)};
  }

 private:
  Scene scene_;
  std::vector<TrueShape> shapes_;
};

// The angular steps that give about `target` points: N ∝ 1 / (Δazimuth · Δelevation), measured
// on a noise-free pilot scan at a coarse step. `scanner` is left with the steps used.
LabeledCloud ScanTerrestrialToCount(const Scene& scene, TerrestrialScanner& scanner, size_t target,
                                    uint64_t seed) {
  TerrestrialScanner pilot = scanner;
  pilot.azimuth_step = pilot.elevation_step = 0.01;
  pilot.noise = {};
  pilot.mixed = {};
  const size_t pilot_points = std::max<size_t>(1, ScanTerrestrial(scene, pilot, seed).size());
  const double step = 0.01 * std::sqrt(static_cast<double>(pilot_points) / target);
  scanner.azimuth_step = scanner.elevation_step = step;
  return ScanTerrestrial(scene, scanner, seed);
}

// As above for a mobile scan, scaling line spacing and profile step together.
LabeledCloud ScanMobileToCount(const Scene& scene, MobileScanner& scanner, size_t target,
                               uint64_t seed) {
  MobileScanner pilot = scanner;
  const double ratio = scanner.line_spacing / scanner.profile_step;
  pilot.profile_step = 0.01;
  pilot.line_spacing = 0.01 * ratio;
  pilot.noise = {};
  pilot.mixed = {};
  pilot.registration = {};
  const size_t pilot_points = std::max<size_t>(1, ScanMobile(scene, pilot, seed).size());
  const double scale = std::sqrt(static_cast<double>(pilot_points) / target);
  scanner.profile_step = 0.01 * scale;
  scanner.line_spacing = 0.01 * ratio * scale;
  return ScanMobile(scene, scanner, seed);
}

void AddRoomShell(SceneBuilder& b) {
  const double w = 10, d = 8, h = 3;
  b.Add("floor", Rectangle({0, 0, 0}, {w, 0, 0}, {0, d, 0}));
  b.Add("ceiling", Rectangle({0, 0, h}, {0, d, 0}, {w, 0, 0}));
  PlanarRegion south = Rectangle({0, 0, 0}, {0, 0, h}, {w, 0, 0});
  AddRectangularHole(south, 1.0, 2.0, 2.2, 4.5);  // a window (z, x)
  b.Add("wall_south", south);
  PlanarRegion north = Rectangle({0, d, 0}, {w, 0, 0}, {0, 0, h});
  AddRectangularHole(north, 6.5, 0.0, 7.5, 2.1);  // a door opening (x, z)
  b.Add("wall_north", north);
  b.Add("wall_west", Rectangle({0, 0, 0}, {0, d, 0}, {0, 0, h}));
  b.Add("wall_east", Rectangle({w, 0, 0}, {0, 0, h}, {0, d, 0}));
}

void AddRoomFurniture(SceneBuilder& b) {
  b.Add("column_1",
        CylinderSurface{.base = {6.8, 1.6, 0}, .axis = V::UnitZ(), .radius = 0.3, .height = 3});
  b.Add("column_2",
        CylinderSurface{.base = {6.8, 6.4, 0}, .axis = V::UnitZ(), .radius = 0.3, .height = 3});
  b.AddBox("table", {1.5, 4.6, 0}, {3.3, 5.8, 0.75}, false);
  b.AddBox("cabinet", {7.2, 3.0, 0}, {8.2, 4.4, 1.9}, false);
  b.Add("ball", SphereSurface{.center = {2.4, 5.2, 1.15}, .radius = 0.4});
  b.Add("lamp_shade", ConeSurface{.apex = {5.0, 2.0, 2.95},
                                  .axis = -V::UnitZ(),
                                  .half_angle = 40.0 * kPi / 180.0,
                                  .min_height = 0.2,
                                  .max_height = 0.7});
}

// A window opening of the facade at y = 8 (facing −y) over [x0, x1] × [z0, z1]: the pane `depth`
// behind the facade and the four reveals.
void AddWindow(SceneBuilder& b, const std::string& name, double x0, double z0, double x1, double z1,
               double depth) {
  const double y = 8.0, w = x1 - x0, h = z1 - z0;
  b.Add(name + "_pane", Rectangle({x0, y + depth, z0}, {w, 0, 0}, {0, 0, h}));
  b.Add(name + "_reveal_left", Rectangle({x0, y, z0}, {0, depth, 0}, {0, 0, h}));
  b.Add(name + "_reveal_right", Rectangle({x1, y, z0}, {0, 0, h}, {0, depth, 0}));
  b.Add(name + "_sill", Rectangle({x0, y, z0}, {w, 0, 0}, {0, depth, 0}));
  b.Add(name + "_head", Rectangle({x0, y, z1}, {0, depth, 0}, {w, 0, 0}));
}

void AddStreet(SceneBuilder& b) {
  PlanarRegion facade = Rectangle({0, 8, 0}, {30, 0, 0}, {0, 0, 12});
  const double columns[] = {3.0, 13.0, 23.0};
  const double rows[][2] = {{0.8, 3.2}, {6.0, 8.4}};
  for (const auto& row : rows) {
    for (double x : columns) AddRectangularHole(facade, x, row[0], x + 4.0, row[1]);
  }
  b.Add("facade", facade);
  b.Add("road", Rectangle({-4, -4, 0}, {38, 0, 0}, {0, 12, 0}));
  int window = 0;
  for (const auto& row : rows) {
    for (double x : columns) {
      AddWindow(b, "window_" + std::to_string(window++), x, row[0], x + 4.0, row[1], 0.2);
    }
  }
  b.Add("lamp_post",
        CylinderSurface{.base = {15, 3, 0}, .axis = V::UnitZ(), .radius = 0.15, .height = 6});
  b.Add("lamp_globe", SphereSurface{.center = {15, 3, 6.35}, .radius = 0.35});
}

void AddPlate(SceneBuilder& b) {
  const double lx = 160, ly = 90, lz = 30;
  PlanarRegion top = Rectangle({0, 0, lz}, {lx, 0, 0}, {0, ly, 0});
  PlanarRegion bottom = Rectangle({0, 0, 0}, {0, ly, 0}, {lx, 0, 0});  // coordinates (y, x)
  for (double x : {25.0, 135.0}) {
    AddCircularHole(top, x, 45, 15);
    AddCircularHole(bottom, 45, x, 15);
    b.Add("hole_" + std::to_string(static_cast<int>(x)),
          CylinderSurface{.base = {x, 45, 0}, .axis = V::UnitZ(), .radius = 15, .height = lz});
  }
  AddCircularHole(top, 80, 45, 35);  // the boss and its fillet
  b.Add("plate_top", top);
  b.Add("plate_bottom", bottom);
  b.Add("plate_front", Rectangle({0, 0, 0}, {lx, 0, 0}, {0, 0, lz}));
  b.Add("plate_back", Rectangle({0, ly, 0}, {0, 0, lz}, {lx, 0, 0}));
  b.Add("plate_left", Rectangle({0, 0, 0}, {0, 0, lz}, {0, ly, 0}));
  b.Add("plate_right", Rectangle({lx, 0, 0}, {0, ly, 0}, {0, 0, lz}));
}

void AddBoss(SceneBuilder& b) {
  const V axis_foot(80, 45, 0);
  // The fillet's tube circle runs at radius 35, height 40; its inner lower quarter (ψ from π to
  // 3π/2) meets the plate at radius 35 and the boss at height 40.
  b.Add("fillet", TorusSurface{.center = axis_foot + V(0, 0, 40),
                               .axis = V::UnitZ(),
                               .reference = V::UnitX(),
                               .major_radius = 35,
                               .minor_radius = 10,
                               .psi_begin = kPi,
                               .psi_extent = kPi / 2});
  b.Add("boss",
        CylinderSurface{
            .base = axis_foot + V(0, 0, 40), .axis = V::UnitZ(), .radius = 25, .height = 30});
  // 45° chamfer from radius 25 at height 70 to radius 15 at height 80: apex at height 95.
  b.Add("chamfer", ConeSurface{.apex = axis_foot + V(0, 0, 95),
                               .axis = -V::UnitZ(),
                               .half_angle = kPi / 4,
                               .min_height = 15,
                               .max_height = 25});
  b.Add("boss_top", Disc(axis_foot + V(0, 0, 80), V::UnitZ(), 15));
}

void AddPipes(SceneBuilder& b) {
  // Pipe A along x at y 2.5, z 3: r 0.35, a reducer over 0.8 m to r 0.2, r 0.2 on.
  b.Add("pipe_a1",
        CylinderSurface{.base = {0, 2.5, 3}, .axis = V::UnitX(), .radius = 0.35, .height = 6});
  const double slope = 0.15 / 0.8, apex_x = 6 + 0.35 / slope;  // the cone opens along −x
  b.Add("reducer", ConeSurface{.apex = {apex_x, 2.5, 3},
                               .axis = -V::UnitX(),
                               .half_angle = std::atan(slope),
                               .min_height = apex_x - 6.8,
                               .max_height = apex_x - 6});
  b.Add("pipe_a2",
        CylinderSurface{.base = {6.8, 2.5, 3}, .axis = V::UnitX(), .radius = 0.2, .height = 7.2});
  // Pipe B along x at y 4, z 3, r 0.3, bending down at x = 10 (elbow radius 0.9) to a riser.
  b.Add("pipe_b1",
        CylinderSurface{.base = {0, 4, 3}, .axis = V::UnitX(), .radius = 0.3, .height = 10});
  b.Add("elbow_down", TorusSurface{.center = {10, 4, 2.1},
                                   .axis = V::UnitY(),
                                   .reference = V::UnitZ(),
                                   .major_radius = 0.9,
                                   .minor_radius = 0.3,
                                   .theta_extent = kPi / 2});
  b.Add("riser_b",
        CylinderSurface{.base = {10.9, 4, 0.3}, .axis = V::UnitZ(), .radius = 0.3, .height = 1.8});
  // Pipe C along x at y 3.2, z 4.3, r 0.25, turning towards +y at x = 12 (elbow radius 0.75).
  b.Add("pipe_c1",
        CylinderSurface{.base = {2, 3.2, 4.3}, .axis = V::UnitX(), .radius = 0.25, .height = 10});
  b.Add("elbow_flat", TorusSurface{.center = {12, 3.95, 4.3},
                                   .axis = V::UnitZ(),
                                   .reference = -V::UnitY(),
                                   .major_radius = 0.75,
                                   .minor_radius = 0.25,
                                   .theta_extent = kPi / 2});
  b.Add(
      "pipe_c2",
      CylinderSurface{.base = {12.75, 3.95, 4.3}, .axis = V::UnitY(), .radius = 0.25, .height = 3});
  b.Add("tank", SphereSurface{.center = {15.5, 6.5, 1.5}, .radius = 1.4});
}

void AddRackSupports(SceneBuilder& b) {
  for (double x : {3.0, 8.5}) {
    const std::string name = "support_" + std::to_string(static_cast<int>(x));
    b.AddBox(name + "_post", {x - 0.15, 5.0, 0}, {x + 0.15, 5.3, 4.6}, false);
    b.AddBox(name + "_beam", {x - 0.15, 1.9, 2.45}, {x + 0.15, 5.0, 2.65}, true);
  }
  b.Add("ground", Rectangle({-2, -3, 0}, {20, 0, 0}, {0, 11, 0}));
}

}  // namespace

BenchmarkScene IndoorRoomScene(size_t points, uint64_t seed) {
  SceneBuilder b;
  AddRoomShell(b);
  AddRoomFurniture(b);
  TerrestrialScanner scanner{.position = {4.2, 3.6, 1.4},
                             .elevation_begin = -50.0 * kPi / 180.0,
                             .elevation_end = 45.0 * kPi / 180.0,
                             .max_range = 30,
                             .noise = {.sigma = 0.001, .sigma_per_range = 0.0002},
                             .mixed = {.probability = 0.3, .min_jump = 0.05}};
  LabeledCloud scan = ScanTerrestrialToCount(b.scene(), scanner, points, seed);
  return b.Finish("room", std::move(scan), scanner);
}

BenchmarkScene StreetFacadeScene(size_t points, uint64_t seed) {
  SceneBuilder b;
  AddStreet(b);
  // Profiles on the facade side, from just past the zenith down to the road beside the vehicle.
  MobileScanner scanner{.trajectory = {{-2, 0, 2.2}, {32, 0, 2.2}},
                        .line_spacing = 0.05,
                        .profile_begin = 0.1,
                        .profile_end = 2.6,
                        .profile_step = 0.005,
                        .max_range = 60,
                        .noise = {.sigma = 0.005, .sigma_per_range = 0.0},
                        .mixed = {.probability = 0.3, .min_jump = 0.1},
                        .registration = {.translation_sigma = 0.01, .rotation_sigma = 0.0005}};
  LabeledCloud scan = ScanMobileToCount(b.scene(), scanner, points, seed);
  return b.Finish("facade", std::move(scan), scanner);
}

BenchmarkScene CadPartScene(size_t points, double noise_fraction, uint64_t seed) {
  SceneBuilder b;
  AddPlate(b);
  AddBoss(b);
  LabeledCloud part = SampleScene(b.scene(), points, seed);
  const Eigen::AlignedBox3f box = part.cloud.BoundingBox();
  AddNormalNoise(part, noise_fraction * box.diagonal().norm(), seed + 1);
  return b.Finish("cad_part", std::move(part), AreaSampling{points});
}

BenchmarkScene PipeRackScene(size_t points, uint64_t seed) {
  SceneBuilder b;
  AddPipes(b);
  AddRackSupports(b);
  TerrestrialScanner scanner{.position = {7, -1.5, 1.6},
                             .elevation_begin = -20.0 * kPi / 180.0,
                             .elevation_end = 60.0 * kPi / 180.0,
                             .max_range = 40,
                             .noise = {.sigma = 0.002, .sigma_per_range = 0.0001},
                             .mixed = {.probability = 0.3, .min_jump = 0.05}};
  LabeledCloud scan = ScanTerrestrialToCount(b.scene(), scanner, points, seed);
  return b.Finish("pipe_rack", std::move(scan), scanner);
}

LabeledCloud NoiseFreeReference(const BenchmarkScene& scene, double density, uint64_t seed) {
  struct Cast {
    const Scene& scene;
    double density;
    uint64_t seed;
    LabeledCloud operator()(const AreaSampling& s) const {
      const auto count = static_cast<size_t>(std::llround(density * density * s.points));
      return SampleScene(scene, count, seed);
    }
    LabeledCloud operator()(TerrestrialScanner s) const {
      s.azimuth_step /= density;
      s.elevation_step /= density;
      s.noise = {};
      s.mixed = {};
      return ScanTerrestrial(scene, s, seed);
    }
    LabeledCloud operator()(MobileScanner s) const {
      s.line_spacing /= density;
      s.profile_step /= density;
      s.noise = {};
      s.mixed = {};
      s.registration = {};
      return ScanMobile(scene, s, seed);
    }
  };
  return std::visit(Cast{scene.scene, std::max(1.0, density), seed}, scene.sensor);
}

}  // namespace primesh::testing
