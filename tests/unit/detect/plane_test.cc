// The plane of shapes.h: exact three-point fits, distances and normals off the plane, an isometric
// and deterministic parameterisation, degenerate triples, and the total-least-squares refit's
// accuracy against σ/√n.
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "gtest/gtest.h"
#include "primesh/detect/shapes.h"
#include "tests/testing/generators.h"
#include "tests/unit/detect/shape_test_support.h"

namespace primesh::detect {
namespace {

using shape_test::LogUniform;
using shape_test::RandomFrame;
using shape_test::RandomGaussian;
using shape_test::RandomUnit;

constexpr int kTrials = 200;

// A random plane of size `scale` (its offset from the origin is up to a few scales) with an
// in-plane frame.
struct RandomPlane {
  Plane plane;
  Eigen::Vector3d foot, e1, e2;
  double scale;

  explicit RandomPlane(RandomStream& rng) {
    scale = LogUniform(rng, 0.01, 100.0);
    const Eigen::Vector3d n = RandomUnit(rng);
    const double d = 3.0 * scale * rng.Normal();
    plane = Plane{n, d};
    foot = -d * n;
    RandomFrame(n, rng, &e1, &e2);
  }
  Eigen::Vector3d At(double x, double y, double h = 0.0) const {
    return foot + scale * (x * e1 + y * e2) + h * plane.normal;
  }
};

TEST(PlaneTest, ThreePointsGiveThePlaneExactly) {
  RandomStream rng(1, "plane_test.exact");
  for (int trial = 0; trial < kTrials; ++trial) {
    const RandomPlane truth(rng);
    const std::vector<Eigen::Vector3d> points = {truth.At(rng.Normal(), rng.Normal()),
                                                 truth.At(rng.Normal(), rng.Normal()),
                                                 truth.At(rng.Normal(), rng.Normal())};
    const std::vector<Eigen::Vector3d> normals(3, truth.plane.normal);
    const std::optional<Plane> fit = FitPlane(points, normals);
    ASSERT_TRUE(fit) << "trial " << trial;
    const double sign = fit->normal.dot(truth.plane.normal) < 0 ? -1.0 : 1.0;
    EXPECT_NEAR((sign * fit->normal - truth.plane.normal).norm(), 0.0, 1e-9) << trial;
    EXPECT_NEAR(fit->normal.norm(), 1.0, 1e-12);
    EXPECT_NEAR(sign * fit->d, truth.plane.d, 1e-9 * (std::abs(truth.plane.d) + truth.scale));
    for (const Eigen::Vector3d& p : points) EXPECT_LT(Distance(*fit, p), 1e-9 * truth.scale);
  }
}

TEST(PlaneTest, NormalsDoNotChangeTheFit) {
  RandomStream rng(2, "plane_test.normals");
  const RandomPlane truth(rng);
  const std::vector<Eigen::Vector3d> points = {truth.At(0, 0), truth.At(1, 0), truth.At(0, 1)};
  const std::vector<Eigen::Vector3d> normals = {RandomUnit(rng), RandomUnit(rng), RandomUnit(rng)};
  const std::optional<Plane> with = FitPlane(points, normals);
  const std::optional<Plane> without = FitPlane(points, {});
  ASSERT_TRUE(with && without);
  EXPECT_EQ(with->normal, without->normal);
  EXPECT_EQ(with->d, without->d);
}

TEST(PlaneTest, DistanceAndNormalOffThePlane) {
  RandomStream rng(3, "plane_test.distance");
  for (int trial = 0; trial < kTrials; ++trial) {
    const RandomPlane truth(rng);
    const double h = truth.scale * 2.0 * rng.Normal();  // either side
    const Eigen::Vector3d p = truth.At(rng.Normal(), rng.Normal(), h);
    EXPECT_NEAR(Distance(truth.plane, p), std::abs(h),
                1e-12 * (truth.scale + std::abs(truth.plane.d)));
    EXPECT_EQ(NormalAt(truth.plane, p), truth.plane.normal);
  }
}

TEST(PlaneTest, ParameterizeIsAnIsometryOfThePlane) {
  RandomStream rng(4, "plane_test.parameterize");
  std::vector<Eigen::Vector3d> normals;
  for (int trial = 0; trial < kTrials; ++trial) normals.push_back(RandomUnit(rng));
  // The frames' special cases: the axes, both signs, and normals in the z = 0 plane.
  for (int axis = 0; axis < 3; ++axis) {
    normals.push_back(Eigen::Vector3d::Unit(axis));
    normals.push_back(-Eigen::Vector3d::Unit(axis));
  }
  normals.push_back(Eigen::Vector3d(1, 1, 0).normalized());
  normals.push_back(Eigen::Vector3d(1, -1, 1e-17).normalized());
  for (const Eigen::Vector3d& n : normals) {
    const double scale = LogUniform(rng, 0.01, 100.0);
    const Plane plane{n, 3.0 * scale * rng.Normal()};
    Eigen::Vector3d e1, e2;
    RandomFrame(n, rng, &e1, &e2);
    const Eigen::Vector3d foot = -plane.d * n;
    std::vector<Eigen::Vector3d> on;
    for (int i = 0; i < 4; ++i)
      on.push_back(foot + scale * (rng.Normal() * e1 + rng.Normal() * e2));
    for (size_t i = 0; i < on.size(); ++i) {
      for (size_t j = i + 1; j < on.size(); ++j) {
        const double uv = (Parameterize(plane, on[i]) - Parameterize(plane, on[j])).norm();
        EXPECT_NEAR(uv, (on[i] - on[j]).norm(), 1e-12 * (scale + std::abs(plane.d)));
      }
      // Off the plane: the coordinates of the projection.
      const Eigen::Vector3d off = on[i] + scale * rng.Normal() * n;
      EXPECT_NEAR((Parameterize(plane, off) - Parameterize(plane, on[i])).norm(), 0.0,
                  1e-12 * (scale + std::abs(plane.d)));
    }
    // A fixed function of the parameters: a copy gives the same coordinates.
    const Plane copy = plane;
    EXPECT_EQ(Parameterize(copy, on[0]), Parameterize(plane, on[0]));
  }
}

TEST(PlaneTest, DegenerateTriplesGiveNullopt) {
  const Eigen::Vector3d a(1, 2, 3), b(4, -1, 0.5), nan(std::nan(""), 0, 0);
  const Eigen::Vector3d inf(std::numeric_limits<double>::infinity(), 0, 0);
  const std::vector<Eigen::Vector3d> z(3, Eigen::Vector3d::UnitZ());
  auto fit = [&](std::vector<Eigen::Vector3d> p) { return FitPlane(p, z); };
  EXPECT_FALSE(fit({a, a, a}));
  EXPECT_FALSE(fit({a, a, b}));
  EXPECT_FALSE(fit({a, b, b}));
  EXPECT_FALSE(fit({a, b, a + 0.37 * (b - a)}));  // collinear
  EXPECT_FALSE(fit({a, b, a + 2.5 * (b - a)}));
  EXPECT_FALSE(fit({a, b, a + 0.5 * (b - a) + 1e-12 * (b - a).cross(Eigen::Vector3d::UnitZ())}));
  EXPECT_FALSE(fit({a, b, nan}));
  EXPECT_FALSE(fit({a, b, inf}));
  EXPECT_FALSE(FitPlane(std::vector<Eigen::Vector3d>{a, b}, z));
  EXPECT_TRUE(fit({a, b, Eigen::Vector3d(0, 0, 0)}));
}

// Refit of a perturbed candidate on a noisy L × L square: the normal's tilt has standard
// deviation √12·σ / (L·√n) per direction, the plane's offset at the centroid σ/√n.
void ExpectRefitWithin(double sigma_fraction, uint64_t seed) {
  RandomStream rng(seed, "plane_test.refit");
  constexpr size_t kCount = 2000;
  for (int trial = 0; trial < 20; ++trial) {
    const double side = LogUniform(rng, 0.01, 100.0);
    const Eigen::Vector3d n = RandomUnit(rng);
    Eigen::Vector3d e1, e2;
    RandomFrame(n, rng, &e1, &e2);
    const Eigen::Vector3d origin = RandomGaussian(rng, 3.0 * side);
    testing::LabeledCloud c =
        testing::SampleRectangle(origin, side * e1, side * e2, kCount, seed * 100 + trial);
    const double sigma = sigma_fraction * side;
    testing::AddNormalNoise(c, sigma, seed * 100 + trial);
    const shape_test::Samples s = shape_test::ToDouble(c);
    const Eigen::Vector3d center = origin + 0.5 * side * (e1 + e2);
    // The candidate: tilted by 5°, shifted by 5 % of the side, normal on the other side.
    const Eigen::Vector3d n0 = -shape_test::Tilt(n, 5.0 * std::numbers::pi / 180.0, rng);
    const Plane initial{n0, -n0.dot(center + 0.05 * side * n)};
    const std::optional<Plane> fit = RefitPlane(initial, s.points, s.normals);
    ASSERT_TRUE(fit) << trial;
    const double root_n = std::sqrt(static_cast<double>(kCount));
    EXPECT_GT(fit->normal.dot(initial.normal), 0.0) << "keeps the candidate's side";
    EXPECT_LT(shape_test::AngleBetweenLines(fit->normal, n),
              6.0 * std::sqrt(12.0) * sigma / (side * root_n))
        << trial;
    EXPECT_LT(Distance(*fit, center), 5.0 * sigma / root_n) << trial;
  }
}

TEST(PlaneTest, RefitRecoversThePlaneFromHalfAPercentNoise) { ExpectRefitWithin(0.005, 5); }
TEST(PlaneTest, RefitRecoversThePlaneFromTwoPercentNoise) { ExpectRefitWithin(0.02, 6); }

TEST(PlaneTest, RefitOfNoiseFreePointsIsExact) {
  RandomStream rng(7, "plane_test.refit_exact");
  for (int trial = 0; trial < 50; ++trial) {
    const RandomPlane truth(rng);
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 50; ++i) points.push_back(truth.At(rng.Normal(), rng.Normal()));
    const std::optional<Plane> fit = RefitPlane(truth.plane, points, {});
    ASSERT_TRUE(fit);
    EXPECT_NEAR((fit->normal - truth.plane.normal).norm(), 0.0, 1e-9);
    EXPECT_NEAR(fit->d, truth.plane.d, 1e-9 * (std::abs(truth.plane.d) + truth.scale));
  }
}

TEST(PlaneTest, RefitOfDegenerateSupportGivesNullopt) {
  const Plane initial{Eigen::Vector3d::UnitZ(), 0.0};
  const Eigen::Vector3d a(1, 2, 3), b(4, -1, 0.5);
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 20; ++i) line.push_back(a + 0.1 * i * (b - a));
  EXPECT_FALSE(RefitPlane(initial, line, {}));
  RandomStream rng(8, "plane_test.refit_line");
  for (int trial = 0; trial < 100; ++trial) {
    const double scale = LogUniform(rng, 0.01, 100.0);
    const Eigen::Vector3d start = RandomGaussian(rng, 10.0 * scale), dir = RandomUnit(rng);
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 200; ++i) points.push_back(start + scale * rng.Normal() * dir);
    EXPECT_FALSE(RefitPlane(initial, points, {})) << trial;
  }
  EXPECT_FALSE(RefitPlane(initial, std::vector<Eigen::Vector3d>(10, a), {}));
  EXPECT_FALSE(RefitPlane(initial, std::vector<Eigen::Vector3d>{a, b}, {}));
  EXPECT_FALSE(
      RefitPlane(initial, std::vector<Eigen::Vector3d>{a, b, Eigen::Vector3d(0, 0, NAN)}, {}));
  EXPECT_TRUE(RefitPlane(initial, std::vector<Eigen::Vector3d>{a, b, Eigen::Vector3d::Zero()}, {}));
}

}  // namespace
}  // namespace primesh::detect
