// The scanner simulator against analytic ground truth: exact ray hits, determinism, the sampling
// pattern of a terrestrial scanner, per-line registration error and mixed pixels.
#include "tests/testing/scanner.h"

#include <cmath>
#include <map>
#include <numbers>
#include <numeric>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "primesh/core/random.h"
#include "primesh/detect/shapes.h"
#include "tests/testing/analytic_scene.h"

namespace primesh::testing {
namespace {

using V = Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

// One surface of every kind in a 20 m box around the origin.
Scene EveryKind() {
  Scene scene;
  PlanarRegion floor = Rectangle({-10, -10, -2}, {20, 0, 0}, {0, 20, 0});
  AddRectangularHole(floor, 1, 1, 3, 3);
  AddCircularHole(floor, 15, 15, 1.5);
  scene.Add(0, floor);
  scene.Add(1, SphereSurface{.center = {4, 4, 0}, .radius = 1.5});
  scene.Add(2,
            CylinderSurface{
                .base = {-4, 4, -2}, .axis = V(1, 0, 1).normalized(), .radius = 0.8, .height = 4});
  scene.Add(3, ConeSurface{.apex = {-4, -4, 2},
                           .axis = -V::UnitZ(),
                           .half_angle = 0.4,
                           .min_height = 0.5,
                           .max_height = 3.5});
  scene.Add(4, TorusSurface{.center = {4, -4, 0},
                            .axis = V(0, 1, 1).normalized(),
                            .reference = V::UnitX(),
                            .major_radius = 1.6,
                            .minor_radius = 0.5});
  scene.Add(5, TorusSurface{.center = {0, 0, 3},
                            .axis = V::UnitX(),
                            .reference = V::UnitY(),
                            .major_radius = 1.0,
                            .minor_radius = 0.3,
                            .theta_begin = 0.3,
                            .theta_extent = kPi / 2,
                            .psi_begin = kPi,
                            .psi_extent = kPi / 2});
  return scene;
}

// The nearest hit along the ray by casting against each surface alone.
std::optional<double> NearestBySurface(const Scene& scene, const V& o, const V& d) {
  std::optional<double> best;
  for (const Surface& s : scene.surfaces()) {
    Scene single;
    single.Add(s.label, s.geometry);
    const std::optional<Hit> hit = single.Cast(o, d);
    if (hit && (!best || hit->t < *best)) best = hit->t;
  }
  return best;
}

TEST(SceneCastTest, HitsAtTheAnalyticDistances) {
  Scene plane, sphere, cylinder, cone, torus, elbow;
  plane.Add(0, Rectangle({-1, -1, 0}, {2, 0, 0}, {0, 2, 0}));
  sphere.Add(0, SphereSurface{.center = {0, 0, 0}, .radius = 2});
  cylinder.Add(0,
               CylinderSurface{.base = {0, 0, -5}, .axis = V::UnitZ(), .radius = 1, .height = 10});
  cone.Add(0, ConeSurface{.apex = {0, 0, 0},
                          .axis = V::UnitZ(),
                          .half_angle = kPi / 4,
                          .min_height = 1,
                          .max_height = 3});
  torus.Add(0, TorusSurface{
                   .center = {0, 0, 0}, .axis = V::UnitZ(), .major_radius = 3, .minor_radius = 1});
  elbow.Add(0, TorusSurface{.center = {0, 0, 0},
                            .axis = V::UnitZ(),
                            .reference = V::UnitX(),
                            .major_radius = 3,
                            .minor_radius = 1,
                            .theta_begin = -kPi / 4,
                            .theta_extent = kPi / 2});
  EXPECT_DOUBLE_EQ(plane.Cast({0.3, 0.4, 5}, -V::UnitZ())->t, 5.0);
  EXPECT_DOUBLE_EQ(sphere.Cast({0, 0, 10}, -V::UnitZ())->t, 8.0);
  EXPECT_DOUBLE_EQ(cylinder.Cast({10, 0, 0}, -V::UnitX())->t, 9.0);
  EXPECT_NEAR(cone.Cast({10, 0, 2}, -V::UnitX())->t, 8.0, 1e-12);
  EXPECT_FALSE(cone.Cast({10, 0, 4}, -V::UnitX()));  // above the frustum
  EXPECT_NEAR(torus.Cast({10, 0, 0}, -V::UnitX())->t, 6.0, 1e-12);
  EXPECT_NEAR(torus.Cast({3, 0, 10}, -V::UnitZ())->t, 9.0, 1e-12);
  EXPECT_FALSE(torus.Cast({0, 0, 10}, -V::UnitZ()));  // down the hole
  // From −x the ray crosses the tube at θ = π (outside the sector) and enters at θ = 0 from the
  // inside of the tube, at x = 2.
  EXPECT_NEAR(elbow.Cast({-10, 0, 0}, V::UnitX())->t, 12.0, 1e-12);
  // Through the window of the plane: no hit.
  PlanarRegion window = Rectangle({-1, -1, 0}, {2, 0, 0}, {0, 2, 0});
  AddRectangularHole(window, 0.5, 0.5, 1.5, 1.5);
  Scene with_hole;
  with_hole.Add(0, window);
  EXPECT_FALSE(with_hole.Cast({0, 0, 5}, -V::UnitZ()));
  EXPECT_TRUE(with_hole.Cast({0.8, 0.8, 5}, -V::UnitZ()));
}

TEST(SceneCastTest, RandomRaysLandOnTheirShapeAndNearest) {
  const Scene scene = EveryKind();
  RandomStream rng(3, "test.rays");
  int hits = 0;
  for (int i = 0; i < 4000; ++i) {
    const V o(12 * rng.UniformDouble() - 6, 12 * rng.UniformDouble() - 6, 8);
    // Aim at a random point near a random surface so that every kind (and grazing rays) occur.
    const V target(16 * rng.UniformDouble() - 8, 16 * rng.UniformDouble() - 8,
                   6 * rng.UniformDouble() - 3);
    const V d = (target - o).normalized();
    const std::optional<Hit> hit = scene.Cast(o, d);
    const std::optional<double> reference = NearestBySurface(scene, o, d);
    ASSERT_EQ(hit.has_value(), reference.has_value());
    if (!hit) continue;
    ++hits;
    EXPECT_EQ(hit->t, *reference);
    const Surface& s = scene.surfaces()[hit->surface];
    const V p = o + hit->t * d;
    EXPECT_LT(detect::Distance(ShapeOf(s.geometry), p), 1e-9 * 20) << "label " << s.label;
    EXPECT_NEAR(hit->normal.norm(), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(hit->normal.dot(detect::NormalAt(ShapeOf(s.geometry), p))), 1.0, 1e-9);
  }
  EXPECT_GT(hits, 1000);
}

TEST(SceneCastTest, GrazingTorusRaysStayAccurate) {
  Scene scene;
  scene.Add(0,
            TorusSurface{
                .center = {0, 0, 0}, .axis = V::UnitZ(), .major_radius = 2, .minor_radius = 0.5});
  const detect::Shape torus = ShapeOf(scene.surfaces()[0].geometry);
  // Horizontal rays at heights just below the top of the tube, z → 0.5: nearly tangent.
  for (double gap : {1e-2, 1e-4, 1e-6, 1e-8}) {
    const std::optional<Hit> hit = scene.Cast({-10, 0, 0.5 - gap}, V::UnitX());
    ASSERT_TRUE(hit) << gap;
    EXPECT_LT(detect::Distance(torus, V(-10, 0, 0.5 - gap) + hit->t * V::UnitX()), 1e-12);
  }
  EXPECT_FALSE(scene.Cast({-10, 0, 0.5 + 1e-9}, V::UnitX()));
}

TEST(TerrestrialScannerTest, NoiselessPointsLieOnTheirShapes) {
  const Scene scene = EveryKind();
  TerrestrialScanner tls{.position = {0, 0, 6},
                         .elevation_begin = -kPi / 2 + 0.05,
                         .elevation_end = 0.0,
                         .azimuth_step = 0.01,
                         .elevation_step = 0.01};
  const LabeledCloud scan = ScanTerrestrial(scene, tls, 1);
  ASSERT_GT(scan.size(), 10000u);
  std::map<int, int> per_label;
  for (size_t k = 0; k < scan.size(); ++k) {
    const int label = scan.label[k];
    ASSERT_GE(label, 0);
    ++per_label[label];
    const V p = scan.cloud.positions[k].cast<double>();
    const detect::Shape shape = ShapeOf(scene.surfaces()[label].geometry);
    EXPECT_LT(detect::Distance(shape, p), 1e-6 * std::max(1.0, p.norm()));
    // True normals face the scanner.
    EXPECT_GE(scan.true_normals[k].cast<double>().dot(tls.position - p), 0.0);
  }
  EXPECT_EQ(per_label.size(), scene.surfaces().size());
  ASSERT_TRUE(scan.cloud.viewpoint);
  EXPECT_EQ(scan.cloud.viewpoint->origin, tls.position);
}

TEST(TerrestrialScannerTest, SameSeedSameScanOtherSeedOtherNoise) {
  const Scene scene = EveryKind();
  TerrestrialScanner tls{.position = {0, 0, 6},
                         .elevation_begin = -kPi / 2 + 0.05,
                         .elevation_end = 0.0,
                         .azimuth_step = 0.02,
                         .elevation_step = 0.02,
                         .noise = {.sigma = 0.01, .sigma_per_range = 0.001},
                         .mixed = {.probability = 0.5, .min_jump = 0.1}};
  const LabeledCloud a = ScanTerrestrial(scene, tls, 7), b = ScanTerrestrial(scene, tls, 7);
  const LabeledCloud c = ScanTerrestrial(scene, tls, 8);
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.cloud.positions, b.cloud.positions);
  EXPECT_EQ(a.label, b.label);
  ASSERT_EQ(a.size(), c.size());  // the same beams hit, with other noise
  EXPECT_NE(a.cloud.positions, c.cloud.positions);
}

TEST(TerrestrialScannerTest, DensityFallsWithRangeAndIncidence) {
  Scene scene;
  scene.Add(0, Rectangle({-40, 5, -2}, {80, 0, 0}, {0, 0, 5}));  // a long wall 5 m away
  TerrestrialScanner tls{.azimuth_begin = 0,
                         .azimuth_end = kPi,
                         .elevation_begin = -0.5,
                         .elevation_end = 0.5,
                         .azimuth_step = 0.002,
                         .elevation_step = 0.002};
  const LabeledCloud scan = ScanTerrestrial(scene, tls, 1);
  auto density = [&](double x0) {  // points per m² in a 2 × 2 m window at x0, z in [−1, 1]
    int n = 0;
    for (const Eigen::Vector3f& p : scan.cloud.positions) {
      n += p.x() >= x0 && p.x() < x0 + 2 && std::abs(p.z()) < 1;
    }
    return n / 4.0;
  };
  const double near = density(-1), far = density(15);
  // cos(incidence) / range²: (1 / 25) against (5 / 16) / 256 ≈ 33 : 1.
  EXPECT_GT(near, 20 * far);
  EXPECT_GT(far, 0);
}

// A mobile scan of the ground from 2 m height: each line's points share their line's offset.
TEST(MobileScannerTest, RegistrationErrorShowsAsLineOffsets) {
  Scene scene;
  scene.Add(0, Rectangle({-5, -20, 0}, {40, 0, 0}, {0, 40, 0}));
  MobileScanner mls{.trajectory = {{0, 0, 2}, {20, 0, 2}},
                    .line_spacing = 0.1,
                    .profile_begin = kPi / 2 + 0.2,
                    .profile_end = 3 * kPi / 2 - 0.2,
                    .profile_step = 0.01,
                    .registration = {.translation_sigma = 0.01}};
  const LabeledCloud scan = ScanMobile(scene, mls, 5);
  const cloud::ScalarAttribute* line = scan.cloud.FindAttribute("line");
  ASSERT_NE(line, nullptr);
  ASSERT_EQ(line->values.size(), scan.size());
  std::map<int, std::vector<double>> heights;
  for (size_t k = 0; k < scan.size(); ++k) {
    heights[static_cast<int>(line->values[k])].push_back(scan.cloud.positions[k].z());
  }
  ASSERT_EQ(heights.size(), 201u);
  double sum = 0, sum2 = 0;
  for (const auto& [index, z] : heights) {
    const double mean = std::accumulate(z.begin(), z.end(), 0.0) / z.size();
    for (double h : z) EXPECT_NEAR(h, mean, 1e-6);  // a rigid shift of the whole line
    sum += mean;
    sum2 += mean * mean;
  }
  const double n = heights.size();
  const double spread = std::sqrt(sum2 / n - (sum / n) * (sum / n));
  EXPECT_NEAR(spread, 0.01, 0.003);

  // Without registration error every line lies on the ground.
  mls.registration = {};
  for (const Eigen::Vector3f& p : ScanMobile(scene, mls, 5).cloud.positions) {
    EXPECT_NEAR(p.z(), 0.0, 1e-6);
  }
}

TEST(MobileScannerTest, RotationErrorTiltsEachLine) {
  Scene scene;
  scene.Add(0, Rectangle({-5, -20, 0}, {40, 0, 0}, {0, 40, 0}));
  MobileScanner mls{.trajectory = {{0, 0, 2}, {5, 0, 2}},
                    .line_spacing = 0.1,
                    .profile_begin = kPi / 2 + 0.2,
                    .profile_end = 3 * kPi / 2 - 0.2,
                    .profile_step = 0.01,
                    .registration = {.rotation_sigma = 0.002}};
  const LabeledCloud scan = ScanMobile(scene, mls, 5);
  double worst = 0;
  for (const Eigen::Vector3f& p : scan.cloud.positions) worst = std::max(worst, double{p.z()});
  // A few mrad at several metres of range: millimetres to centimetres off the ground.
  EXPECT_GT(worst, 0.002);
  EXPECT_LT(worst, 0.1);
}

TEST(MixedPixelTest, DiscontinuitiesGiveLabelledOutliersBetweenTheSurfaces) {
  Scene scene;
  scene.Add(0, Rectangle({-20, 10, -10}, {40, 0, 0}, {0, 0, 20}));  // background wall, y = 10
  scene.Add(1, Rectangle({-1, 4, -1}, {2, 0, 0}, {0, 0, 2}));       // a plate in front, y = 4
  TerrestrialScanner tls{.azimuth_begin = kPi / 4,
                         .azimuth_end = 3 * kPi / 4,
                         .elevation_begin = -0.5,
                         .elevation_end = 0.5,
                         .azimuth_step = 0.005,
                         .elevation_step = 0.005,
                         .mixed = {.probability = 1.0, .min_jump = 0.5}};
  const LabeledCloud scan = ScanTerrestrial(scene, tls, 2);
  double farthest_wall = 0;
  for (size_t k = 0; k < scan.size(); ++k) {
    if (scan.label[k] == 0)
      farthest_wall = std::max(farthest_wall, double{scan.cloud.positions[k].norm()});
  }
  int mixed = 0;
  for (size_t k = 0; k < scan.size(); ++k) {
    if (scan.label[k] >= 0) {
      EXPECT_EQ(scan.is_outlier[k], 0);
      continue;
    }
    ++mixed;
    EXPECT_EQ(scan.is_outlier[k], 1);
    EXPECT_EQ(scan.true_normals[k], Eigen::Vector3f::Zero());
    // Its range lies between the plate's and the wall's.
    const double range = scan.cloud.positions[k].norm();
    EXPECT_GE(range, 4.0 - 1e-5);
    EXPECT_LE(range, farthest_wall + 1e-5);
  }
  // About the plate's outline, in both directions, on both sides of the edge.
  EXPECT_GT(mixed, 100);
  EXPECT_LT(mixed, scan.size() / 10);

  tls.mixed.probability = 0.0;
  for (int label : ScanTerrestrial(scene, tls, 2).label) EXPECT_GE(label, 0);
}

TEST(ScannerNoiseTest, TrueSigmaIsTheRangeNoiseAlongTheNormal) {
  Scene scene;
  scene.Add(0, Rectangle({-20, 5, -10}, {40, 0, 0}, {0, 0, 20}));
  TerrestrialScanner tls{.azimuth_begin = kPi / 4,
                         .azimuth_end = 3 * kPi / 4,
                         .elevation_begin = -0.3,
                         .elevation_end = 0.3,
                         .azimuth_step = 0.01,
                         .elevation_step = 0.01,
                         .noise = {.sigma = 0.002, .sigma_per_range = 0.001}};
  const LabeledCloud scan = ScanTerrestrial(scene, tls, 4);
  double sum2 = 0, expected2 = 0;
  for (size_t k = 0; k < scan.size(); ++k) {
    const double off = scan.cloud.positions[k].y() - 5.0;
    sum2 += off * off;
    expected2 += double{scan.true_sigma[k]} * scan.true_sigma[k];
  }
  EXPECT_NEAR(std::sqrt(sum2 / expected2), 1.0, 0.05);
}

}  // namespace
}  // namespace primesh::testing
