// The sphere of shapes.h: exact fits from two oriented points, the rejection rules (parallel
// normals, unequal radii), distances and normals inside and outside, the longitude–latitude
// parameterisation, and the geometric refit's accuracy against σ/√n.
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
using shape_test::RandomGaussian;
using shape_test::RandomSign;
using shape_test::RandomUnit;

constexpr double kPi = std::numbers::pi;
constexpr int kTrials = 200;

// Radii over four decades, centres up to a few radii from the origin.
Sphere RandomSphere(RandomStream& rng) {
  const double radius = LogUniform(rng, 0.01, 100.0);
  return Sphere{RandomGaussian(rng, 3.0 * radius), radius};
}

Eigen::Vector3d OnSphere(const Sphere& s, double longitude, double latitude) {
  return s.center + s.radius * Eigen::Vector3d(std::cos(latitude) * std::cos(longitude),
                                               std::cos(latitude) * std::sin(longitude),
                                               std::sin(latitude));
}

TEST(SphereTest, TwoOrientedPointsGiveTheSphereExactly) {
  RandomStream rng(1, "sphere_test.exact");
  for (int trial = 0; trial < kTrials; ++trial) {
    const Sphere truth = RandomSphere(rng);
    const Eigen::Vector3d d1 = RandomUnit(rng);
    Eigen::Vector3d d2;
    do {
      d2 = RandomUnit(rng);
    } while (d1.cross(d2).norm() < 0.1);  // at least ~6° apart, and not antipodal
    const std::vector<Eigen::Vector3d> points = {truth.center + truth.radius * d1,
                                                 truth.center + truth.radius * d2};
    // The normals' signs must not matter.
    const std::vector<Eigen::Vector3d> normals = {RandomSign(rng) * d1, RandomSign(rng) * d2};
    const std::optional<Sphere> fit = FitSphere(points, normals);
    ASSERT_TRUE(fit) << trial;
    const double scale = truth.radius + truth.center.norm();
    EXPECT_NEAR((fit->center - truth.center).norm(), 0.0, 1e-9 * scale) << trial;
    EXPECT_NEAR(fit->radius, truth.radius, 1e-9 * scale) << trial;
  }
}

TEST(SphereTest, NearParallelNormalsGiveNullopt) {
  const Sphere s{Eigen::Vector3d(1, -2, 0.5), 3.0};
  const Eigen::Vector3d d(0.48, 0.6, 0.64);
  // Antipodal points: the two normal lines coincide, the centre is anywhere on them.
  EXPECT_FALSE(FitSphere(std::vector<Eigen::Vector3d>{s.center + 3 * d, s.center - 3 * d},
                         std::vector<Eigen::Vector3d>{d, -d}));
  // Two points 1e-6 rad apart.
  const Eigen::Vector3d e = (d + 1e-6 * Eigen::Vector3d(0.8, -0.64, 0).normalized()).normalized();
  EXPECT_FALSE(FitSphere(std::vector<Eigen::Vector3d>{s.center + 3 * d, s.center + 3 * e},
                         std::vector<Eigen::Vector3d>{d, e}));
  // The same oriented point twice.
  EXPECT_FALSE(FitSphere(std::vector<Eigen::Vector3d>{s.center + 3 * d, s.center + 3 * d},
                         std::vector<Eigen::Vector3d>{d, d}));
}

TEST(SphereTest, OtherDegenerateInputsGiveNullopt) {
  const Eigen::Vector3d p(1, 2, 3), q(2, 2, 3), x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  using V = std::vector<Eigen::Vector3d>;
  EXPECT_FALSE(FitSphere(V{p, p}, V{x, y}));  // one point, two normals: radius 0
  EXPECT_FALSE(FitSphere(V{p, q}, V{x, Eigen::Vector3d::Zero()}));
  EXPECT_FALSE(FitSphere(V{p, Eigen::Vector3d(NAN, 0, 0)}, V{x, y}));
  EXPECT_FALSE(
      FitSphere(V{p, q}, V{x, Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0)}));
  EXPECT_FALSE(FitSphere(V{p}, V{x}));
  EXPECT_FALSE(FitSphere(V{p, q, p}, V{x, y, x}));
}

// The normal lines of (0, 0, 0; z) and (1, 0, 0; n2) meet at (0, 0, c): the points' distances to
// it are c and |(−1, 0, c)|, equal only on a sphere. Within the factor 1.5 of the construction
// the candidate is kept (the detector's tests judge it), beyond it not.
TEST(SphereTest, UnequalRadiiBeyondTheFactorGiveNullopt) {
  using V = std::vector<Eigen::Vector3d>;
  const V points = {Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX()};
  auto fit = [&](double c) {
    return FitSphere(points, V{Eigen::Vector3d::UnitZ(), Eigen::Vector3d(-1, 0, c).normalized()});
  };
  EXPECT_TRUE(fit(2.0));   // radii 2 and 2.24
  EXPECT_TRUE(fit(1.0));   // 1 and 1.41
  EXPECT_FALSE(fit(0.5));  // 0.5 and 1.12
  EXPECT_FALSE(fit(0.1));
}

TEST(SphereTest, DistanceAndNormalInsideAndOutside) {
  RandomStream rng(2, "sphere_test.distance");
  for (int trial = 0; trial < kTrials; ++trial) {
    const Sphere s = RandomSphere(rng);
    const Eigen::Vector3d dir = RandomUnit(rng);
    const double rho = 3.0 * s.radius * rng.UniformDouble();  // inside and outside
    const Eigen::Vector3d p = s.center + rho * dir;
    const double scale = s.radius + s.center.norm();
    EXPECT_NEAR(Distance(s, p), std::abs(rho - s.radius), 1e-12 * scale);
    if (rho > 1e-3 * s.radius) {
      EXPECT_NEAR((NormalAt(s, p) - dir).norm(), 0.0, 1e-9 * scale / rho);
    }
  }
  const Sphere s{Eigen::Vector3d(1, 2, 3), 2.0};
  EXPECT_DOUBLE_EQ(Distance(s, s.center), 2.0);
  EXPECT_TRUE(NormalAt(s, s.center).allFinite());
  EXPECT_NEAR(NormalAt(s, s.center).norm(), 1.0, 1e-15);
}

TEST(SphereTest, ParameterizeIsRadiusTimesLongitudeAndLatitude) {
  RandomStream rng(3, "sphere_test.parameterize");
  for (int trial = 0; trial < kTrials; ++trial) {
    const Sphere s = RandomSphere(rng);
    const double longitude = kPi * (2.0 * rng.UniformDouble() - 1.0) * 0.999;
    const double latitude = 0.5 * kPi * (2.0 * rng.UniformDouble() - 1.0) * 0.999;
    const Eigen::Vector3d p = OnSphere(s, longitude, latitude);
    const double tolerance = 1e-9 * (s.radius + s.center.norm());
    const Eigen::Vector2d uv = Parameterize(s, p);
    EXPECT_NEAR(uv.x(), s.radius * longitude, tolerance);
    EXPECT_NEAR(uv.y(), s.radius * latitude, tolerance);
    // Off the surface, the coordinates of the radial projection.
    const Eigen::Vector3d off = s.center + (0.2 + 2.0 * rng.UniformDouble()) * (p - s.center);
    EXPECT_NEAR((Parameterize(s, off) - uv).norm(), 0.0, tolerance);
    // A meridian's arc has its length in v at any latitude.
    const double step = 1e-3;
    if (std::abs(latitude) < 0.5 * kPi - 2 * step) {
      const Eigen::Vector2d next = Parameterize(s, OnSphere(s, longitude, latitude + step));
      EXPECT_NEAR((next - uv).norm(), s.radius * step, tolerance);
    }
    const Sphere copy = s;
    EXPECT_EQ(Parameterize(copy, p), uv);
  }
}

// Near the equator the parameterisation is a local isometry: chords of 0.1 % of the radius keep
// their length to the stretch 1/cos(latitude) − 1 < 1.3e-3 at |latitude| < 0.05.
TEST(SphereTest, ParameterizeIsALocalIsometryNearTheEquator) {
  RandomStream rng(4, "sphere_test.isometry");
  for (int trial = 0; trial < kTrials; ++trial) {
    const Sphere s = RandomSphere(rng);
    const double longitude = 0.99 * kPi * (2.0 * rng.UniformDouble() - 1.0);
    const double latitude = 0.05 * (2.0 * rng.UniformDouble() - 1.0);
    const double heading = 2.0 * kPi * rng.UniformDouble(), step = 1e-3;
    const Eigen::Vector3d p = OnSphere(s, longitude, latitude);
    const Eigen::Vector3d q =
        OnSphere(s, longitude + step * std::cos(heading), latitude + step * std::sin(heading));
    const double uv = (Parameterize(s, p) - Parameterize(s, q)).norm();
    EXPECT_NEAR(uv / (p - q).norm(), 1.0, 1.5e-3) << trial;
  }
}

Sphere Perturbed(const Sphere& s, RandomStream& rng) {
  return Sphere{s.center + 0.1 * s.radius * RandomUnit(rng), 1.1 * s.radius};
}

// Refit of a perturbed candidate (centre 10 % of the radius off, radius 10 % too large) on n
// noisy samples. Over the whole sphere the centre has covariance 3σ²/n per coordinate and the
// radius variance σ²/n; over the upper hemisphere the centre's z and the radius are coupled:
// variances 12σ²/n and 4σ²/n. The bounds are 5 to 6 standard deviations.
void ExpectRefitWithin(double sigma_fraction, bool hemisphere, uint64_t seed) {
  RandomStream rng(seed, "sphere_test.refit");
  constexpr size_t kCount = 2000;
  for (int trial = 0; trial < 20; ++trial) {
    const Sphere truth = RandomSphere(rng);
    testing::LabeledCloud c = testing::SampleSphere(
        truth.center, truth.radius, hemisphere ? 2 * kCount : kCount, seed * 100 + trial);
    const double sigma = sigma_fraction * truth.radius;
    testing::AddNormalNoise(c, sigma, seed * 100 + trial);
    shape_test::Samples s = shape_test::ToDouble(c);
    if (hemisphere) {
      shape_test::Samples upper;
      for (size_t i = 0; i < s.points.size(); ++i) {
        if (s.normals[i].z() > 0) {
          upper.points.push_back(s.points[i]);
          upper.normals.push_back(s.normals[i]);
        }
      }
      s = upper;
    }
    const double root_n = std::sqrt(static_cast<double>(s.points.size()));
    const std::optional<Sphere> fit = RefitSphere(Perturbed(truth, rng), s.points, s.normals);
    ASSERT_TRUE(fit) << trial;
    const double center_bound = (hemisphere ? 20.0 : 10.0) * sigma / root_n;
    const double radius_bound = (hemisphere ? 12.0 : 5.0) * sigma / root_n;
    EXPECT_LT((fit->center - truth.center).norm(), center_bound) << trial;
    EXPECT_NEAR(fit->radius, truth.radius, radius_bound) << trial;
  }
}

TEST(SphereTest, RefitRecoversTheSphereFromHalfAPercentNoise) {
  ExpectRefitWithin(0.005, false, 5);
}
TEST(SphereTest, RefitRecoversTheSphereFromTwoPercentNoise) { ExpectRefitWithin(0.02, false, 6); }
TEST(SphereTest, RefitRecoversAHemisphereFromHalfAPercentNoise) {
  ExpectRefitWithin(0.005, true, 7);
}
TEST(SphereTest, RefitRecoversAHemisphereFromTwoPercentNoise) { ExpectRefitWithin(0.02, true, 8); }

TEST(SphereTest, RefitOfNoiseFreePointsIsExact) {
  RandomStream rng(9, "sphere_test.refit_exact");
  for (int trial = 0; trial < 50; ++trial) {
    const Sphere truth = RandomSphere(rng);
    std::vector<Eigen::Vector3d> points;
    // A 60° cap: a RANSAC support is rarely the whole sphere.
    const Eigen::Vector3d pole = RandomUnit(rng);
    while (points.size() < 200) {
      const Eigen::Vector3d d = RandomUnit(rng);
      if (d.dot(pole) > 0.5) points.push_back(truth.center + truth.radius * d);
    }
    const std::optional<Sphere> fit = RefitSphere(Perturbed(truth, rng), points, {});
    ASSERT_TRUE(fit) << trial;
    const double scale = truth.radius + truth.center.norm();
    EXPECT_NEAR((fit->center - truth.center).norm(), 0.0, 1e-9 * scale) << trial;
    EXPECT_NEAR(fit->radius, truth.radius, 1e-9 * scale) << trial;
  }
}

TEST(SphereTest, RefitOfDegenerateSupportGivesNullopt) {
  const Sphere initial{Eigen::Vector3d(0, 0, 0.3), 1.2};
  // Points on one circle lie on a one-parameter family of spheres.
  std::vector<Eigen::Vector3d> circle;
  for (int i = 0; i < 100; ++i) {
    const double a = 2.0 * kPi * i / 100;
    circle.emplace_back(std::cos(a), std::sin(a), 0.0);
  }
  EXPECT_FALSE(RefitSphere(initial, circle, {}));
  EXPECT_FALSE(
      RefitSphere(initial, std::vector<Eigen::Vector3d>(10, Eigen::Vector3d(1, 2, 3)), {}));
  const std::vector<Eigen::Vector3d> three = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                              Eigen::Vector3d::UnitZ()};
  EXPECT_FALSE(RefitSphere(initial, three, {}));
  std::vector<Eigen::Vector3d> with_nan = circle;
  with_nan.emplace_back(0.0, NAN, 1.0);
  EXPECT_FALSE(RefitSphere(initial, with_nan, {}));
  std::vector<Eigen::Vector3d> four = three;
  four.push_back(-Eigen::Vector3d::UnitX());
  EXPECT_FALSE(RefitSphere(Sphere{initial.center, 0.0}, four, {}));
  EXPECT_FALSE(RefitSphere(Sphere{initial.center, NAN}, four, {}));
  EXPECT_TRUE(RefitSphere(initial, four, {}));  // four points on a sphere determine it
}

}  // namespace
}  // namespace primesh::detect
