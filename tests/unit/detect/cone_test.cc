// The cone of shapes.h against ground truth: exact recovery from noise-free minimal sets, Distance
// and NormalAt against a brute-force nearest point of the surface, the development's isometry,
// refits on noisy samples from a perturbed start, and nullopt (never NaN) for degenerate input.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include "Eigen/Geometry"
#include "gtest/gtest.h"
#include "primesh/core/random.h"
#include "primesh/detect/shapes.h"
#include "tests/testing/generators.h"
#include "tests/unit/detect/brute_force.h"

namespace primesh::detect {
namespace {

using ground_truth::BruteForceNearest;
using ground_truth::FiniteDifferenceNormal;
using ground_truth::NearestSample;

constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180.0;

double Uniform(RandomStream& rng, double lo, double hi) {
  return lo + (hi - lo) * rng.UniformDouble();
}

Eigen::Vector3d RandomUnit(RandomStream& rng) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = rng.Normal();
  return v.normalized();
}

// Uniform in the cube [−half, half]³ (one draw per statement: argument order is unspecified).
Eigen::Vector3d RandomPoint(RandomStream& rng, double half) {
  Eigen::Vector3d p;
  for (int i = 0; i < 3; ++i) p[i] = Uniform(rng, -half, half);
  return p;
}

double AngleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

// A cone with the tests' own frame, for exact surface points in double precision:
// X(ℓ, φ) = apex + ℓ·(sin α·radial(φ) + cos α·axis).
struct TestCone {
  Cone cone;
  Eigen::Vector3d e1, e2;

  Eigen::Vector3d Radial(double phi) const { return std::cos(phi) * e1 + std::sin(phi) * e2; }
  Eigen::Vector3d At(double l, double phi) const {
    return cone.apex +
           l * (std::sin(cone.half_angle) * Radial(phi) + std::cos(cone.half_angle) * cone.axis);
  }
  Eigen::Vector3d Normal(double phi) const {  // outward
    return std::cos(cone.half_angle) * Radial(phi) - std::sin(cone.half_angle) * cone.axis;
  }
};

TestCone MakeCone(const Eigen::Vector3d& apex, const Eigen::Vector3d& axis, double half_angle) {
  TestCone c{{apex, axis.normalized(), half_angle}, {}, {}};
  c.e1 = ground_truth::AnyPerpendicular(c.cone.axis);
  c.e2 = c.cone.axis.cross(c.e1);
  return c;
}

TestCone RandomCone(RandomStream& rng, double min_angle, double max_angle) {
  // One draw per statement: the order of a call's arguments is unspecified.
  const Eigen::Vector3d apex = RandomPoint(rng, 10);
  const Eigen::Vector3d axis = RandomUnit(rng);
  const double half_angle = Uniform(rng, min_angle, max_angle);
  return MakeCone(apex, axis, half_angle);
}

// `axis` turned by `angle` about a random perpendicular.
Eigen::Vector3d Tilt(const Eigen::Vector3d& axis, double angle, RandomStream& rng) {
  const Eigen::Vector3d perpendicular = axis.cross(RandomUnit(rng)).normalized();
  return Eigen::AngleAxisd(angle, perpendicular) * axis;
}

bool IsValid(const Cone& c) {
  return c.apex.allFinite() && c.axis.allFinite() && std::abs(c.axis.norm() - 1.0) < 1e-9 &&
         c.half_angle > 0.0 && c.half_angle < kPi / 2;
}

// ---- FitCone ----------------------------------------------------------------------------------

TEST(FitConeTest, RecoversRandomConesExactlyFromThreeOrientedPoints) {
  for (uint64_t seed = 0; seed < 500; ++seed) {
    RandomStream rng(seed, "cone_test.fit");
    const TestCone c = RandomCone(rng, 3 * kDegree, 85 * kDegree);
    const double scale = std::exp(Uniform(rng, std::log(0.1), std::log(10.0)));
    const double phi0 = Uniform(rng, 0, 2 * kPi);
    // Spread around the axis, in random order (the axis's orientation must not depend on it).
    int order[3] = {0, 1, 2};
    for (int i = 2; i > 0; --i) std::swap(order[i], order[rng.UniformIndex(i + 1)]);
    Eigen::Vector3d p[3], n[3];
    for (int i = 0; i < 3; ++i) {
      const double phi = phi0 + 2 * kPi * order[i] / 3 + Uniform(rng, -0.6, 0.6);
      p[i] = c.At(scale * Uniform(rng, 1, 4), phi);
      n[i] = (rng.UniformDouble() < 0.5 ? 1.0 : -1.0) * c.Normal(phi);  // signs are ignored
    }
    const std::optional<Cone> fit = FitCone(p, n);
    ASSERT_TRUE(fit.has_value()) << "seed " << seed;
    const double size = std::max(c.cone.apex.norm(), 4 * scale);
    EXPECT_LE((fit->apex - c.cone.apex).norm(), 1e-8 * size) << "seed " << seed;
    EXPECT_LE((fit->axis - c.cone.axis).norm(), 1e-8) << "seed " << seed;  // into the cone
    EXPECT_NEAR(fit->half_angle, c.cone.half_angle, 1e-8) << "seed " << seed;
  }
}

TEST(FitConeTest, AcceptsHalfAnglesJustInsideTheDocumentedRange) {
  for (double degrees : {1.5, 10.0, 45.0, 80.0, 88.5}) {
    const TestCone c = MakeCone({1, 2, 3}, {0.3, -0.2, 0.9}, degrees * kDegree);
    const Eigen::Vector3d p[3] = {c.At(1, 0.1), c.At(2, 2.0), c.At(1.5, 4.0)};
    const Eigen::Vector3d n[3] = {c.Normal(0.1), c.Normal(2.0), c.Normal(4.0)};
    const std::optional<Cone> fit = FitCone(p, n);
    ASSERT_TRUE(fit.has_value()) << degrees;
    EXPECT_NEAR(fit->half_angle, c.cone.half_angle, 1e-9) << degrees;
  }
}

TEST(FitConeTest, RejectsHalfAnglesOutsideOneToEightyNineDegrees) {
  for (double degrees : {0.2, 0.9, 89.1, 89.8}) {
    const TestCone c = MakeCone({1, 2, 3}, {0.3, -0.2, 0.9}, degrees * kDegree);
    const Eigen::Vector3d p[3] = {c.At(1, 0.1), c.At(2, 2.0), c.At(1.5, 4.0)};
    const Eigen::Vector3d n[3] = {c.Normal(0.1), c.Normal(2.0), c.Normal(4.0)};
    EXPECT_FALSE(FitCone(p, n).has_value()) << degrees;
  }
}

TEST(FitConeTest, RejectsDegenerateMinimalSets) {
  const TestCone c = MakeCone({0, 0, 0}, {0, 0, 1}, 30 * kDegree);
  const Eigen::Vector3d p[3] = {c.At(1, 0.0), c.At(2, 2.0), c.At(1.5, 4.0)};
  const Eigen::Vector3d n[3] = {c.Normal(0.0), c.Normal(2.0), c.Normal(4.0)};
  ASSERT_TRUE(FitCone(p, n).has_value());
  auto fit = [](std::vector<Eigen::Vector3d> points, std::vector<Eigen::Vector3d> normals) {
    return FitCone(points, normals);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  // Sizes.
  EXPECT_FALSE(fit({p[0], p[1]}, {n[0], n[1]}));
  EXPECT_FALSE(fit({p[0], p[1], p[2], p[0]}, {n[0], n[1], n[2], n[0]}));
  EXPECT_FALSE(fit({p[0], p[1], p[2]}, {n[0], n[1]}));
  // Non-finite or zero input.
  EXPECT_FALSE(fit({p[0], {nan, 0, 0}, p[2]}, {n[0], n[1], n[2]}));
  EXPECT_FALSE(fit({p[0], p[1], p[2]}, {n[0], {0, inf, 0}, n[2]}));
  EXPECT_FALSE(fit({p[0], p[1], p[2]}, {n[0], Eigen::Vector3d::Zero(), n[2]}));
  // Coincident points.
  EXPECT_FALSE(fit({p[0], p[0], p[0]}, {n[0], n[1], n[2]}));
  // Three points of a plane, one normal.
  EXPECT_FALSE(fit({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}}));
  // Three points of a cylinder: the normals are coplanar, the tangent planes share a direction.
  EXPECT_FALSE(
      fit({{1, 0, 0}, {0, 1, 2}, {-0.6, -0.8, 5}}, {{1, 0, 0}, {0, 1, 0}, {-0.6, -0.8, 0}}));
  // Two points on one generator: the same tangent plane twice.
  EXPECT_FALSE(fit({c.At(1, 0.0), c.At(3, 0.0), p[2]}, {n[0], n[0], n[2]}));
  // A point at the apex (its "normal" independent of the others'): no direction from the apex.
  EXPECT_FALSE(
      fit({c.cone.apex, p[1], p[2]}, {Eigen::Vector3d(0.2, 0.1, 1).normalized(), n[1], n[2]}));
}

// Random and nearly degenerate oriented triples: either nullopt or a valid cone in the documented
// range that passes through its three points (the construction's invariant).
TEST(FitConeTest, NeverReturnsNonFiniteOrOutOfRangeCones) {
  int accepted = 0;
  for (uint64_t seed = 0; seed < 20000; ++seed) {
    RandomStream rng(seed, "cone_test.fuzz");
    Eigen::Vector3d p[3], n[3];
    const int kind = static_cast<int>(seed % 4);
    for (int i = 0; i < 3; ++i) {
      p[i] = RandomPoint(rng, 0.5) + Eigen::Vector3d::Constant(0.5);
      n[i] = RandomUnit(rng);
    }
    const double tiny = std::pow(10.0, -Uniform(rng, 3, 15));
    if (kind == 1) {  // a cylinder's normals, slightly disturbed
      for (int i = 0; i < 3; ++i) {
        const double phi = Uniform(rng, 0, 2 * kPi);
        n[i] = Eigen::Vector3d(std::cos(phi), std::sin(phi), tiny * rng.Normal()).normalized();
        p[i] = n[i] + Eigen::Vector3d(0, 0, Uniform(rng, 0, 3));
      }
    } else if (kind == 2) {  // a plane's normals, slightly disturbed
      for (int i = 0; i < 3; ++i) {
        p[i].z() = 0;
        n[i] = (Eigen::Vector3d::UnitZ() + tiny * RandomUnit(rng)).normalized();
      }
    } else if (kind == 3) {  // nearly coincident points
      p[1] = p[0] + tiny * RandomUnit(rng);
      p[2] = p[0] + tiny * RandomUnit(rng);
    }
    const std::optional<Cone> fit = FitCone(p, n);
    if (!fit) continue;
    ++accepted;
    ASSERT_TRUE(IsValid(*fit)) << "seed " << seed;
    EXPECT_GT(fit->half_angle, 1 * kDegree) << "seed " << seed;
    EXPECT_LT(fit->half_angle, 89 * kDegree) << "seed " << seed;
    const double reach = std::max((fit->apex - p[0]).norm(), 1.0);
    for (int i = 0; i < 3; ++i) {
      EXPECT_LE(Distance(*fit, p[i]), 1e-6 * reach) << "seed " << seed << " point " << i;
    }
  }
  EXPECT_GT(accepted, 1000);  // the test exercises the accepted path, too
}

// ---- Distance, NormalAt --------------------------------------------------------------------

TEST(ConeGeometryTest, DistanceAndNormalMatchTheBruteForceNearestPoint) {
  int normals_checked = 0;
  for (uint64_t seed = 0; seed < 30; ++seed) {
    RandomStream rng(seed, "cone_test.distance");
    const TestCone c = RandomCone(rng, 5 * kDegree, 80 * kDegree);
    const double sin_a = std::sin(c.cone.half_angle), cos_a = std::cos(c.cone.half_angle);
    for (int q = 0; q < 60; ++q) {
      const int kind = q % 6;
      const double l = Uniform(rng, 0.2, 3), phi = Uniform(rng, 0, 2 * kPi);
      Eigen::Vector3d p;
      switch (kind) {
        case 0:  // outside, near the surface
          p = c.At(l, phi) + Uniform(rng, 0.01, 0.5) * c.Normal(phi);
          break;
        case 1:  // inside
          p = c.At(l, phi) - Uniform(rng, 0.05, 0.95) * l * sin_a * c.Normal(phi) / cos_a;
          break;
        case 2: {  // behind the apex: within 90° − α of −axis
          const double gamma = Uniform(rng, 0, kPi / 2 - c.cone.half_angle - 1 * kDegree);
          p = c.cone.apex + l * (-std::cos(gamma) * c.cone.axis + std::sin(gamma) * c.Radial(phi));
          break;
        }
        case 3:  // anywhere near the apex
          p = c.cone.apex + Uniform(rng, 0.01, 1) * RandomUnit(rng);
          break;
        case 4:  // anywhere
          p = c.cone.apex + RandomPoint(rng, 5);
          break;
        default:  // on the axis, in front of the apex (every half-plane is nearest)
          p = c.cone.apex + l * c.cone.axis;
          break;
      }
      // A chart without the apex's singularity (in (ℓ, φ) every φ is the apex at ℓ = 0, and a
      // search stuck there cannot find the azimuth): (x, y) ↦ ℓ = |(x, y)|, φ = atan2(y, x).
      auto surface = [&](double x, double y) { return c.At(std::hypot(x, y), std::atan2(y, x)); };
      const double reach = 2 * (p - c.cone.apex).norm() + 1;
      const NearestSample truth =
          BruteForceNearest(surface, p, {-reach, reach, false}, {-reach, reach, false}, 128);
      const double nearest_l = std::hypot(truth.s, truth.t);
      const std::string where = "seed " + std::to_string(seed) + " query " + std::to_string(q);
      EXPECT_NEAR(Distance(c.cone, p), truth.distance, 1e-9 * (1 + truth.distance)) << where;
      const Eigen::Vector3d normal = NormalAt(c.cone, p);
      ASSERT_TRUE(normal.allFinite()) << where;
      EXPECT_NEAR(normal.norm(), 1.0, 1e-12) << where;
      // The apex (nearest behind it) has no normal; on the axis the nearest point is a circle.
      ASSERT_FALSE(truth.s_at_bound || truth.t_at_bound) << where;  // the chart reaches far enough
      if (kind == 5 || nearest_l < 1e-3) continue;
      Eigen::Vector3d expected = FiniteDifferenceNormal(surface, truth.s, truth.t, 1e-8, 1e-8);
      const double nearest_phi = std::atan2(truth.t, truth.s);
      if (expected.dot(c.Radial(nearest_phi)) < 0) expected = -expected;  // away from the axis
      EXPECT_GT(normal.dot(expected), 1 - 1e-8) << where;
      ++normals_checked;
    }
  }
  EXPECT_GT(normals_checked, 1000);
}

// Along a surface normal the distance is the offset, on both sides (inside up to the axis).
TEST(ConeGeometryTest, DistanceIsTheOffsetAlongTheNormal) {
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    RandomStream rng(seed, "cone_test.offset");
    const TestCone c = RandomCone(rng, 2 * kDegree, 88 * kDegree);
    const double l = Uniform(rng, 0.1, 5), phi = Uniform(rng, 0, 2 * kPi);
    const double inside_limit = l * std::tan(c.cone.half_angle);  // where the normal meets the axis
    const double offset = Uniform(rng, -0.99 * inside_limit, 3);
    const Eigen::Vector3d p = c.At(l, phi) + offset * c.Normal(phi);
    EXPECT_NEAR(Distance(c.cone, p), std::abs(offset), 1e-11 * (1 + c.cone.apex.norm()))
        << "seed " << seed;
    EXPECT_GT(NormalAt(c.cone, p).dot(c.Normal(phi)), 1 - 1e-12) << "seed " << seed;
  }
}

TEST(ConeGeometryTest, SampleConeLiesOnTheConeWithItsNormals) {
  const Eigen::Vector3d apex(1, -2, 0.5), axis = Eigen::Vector3d(1, 1, 2).normalized();
  const Cone cone{apex, axis, 25 * kDegree};
  const testing::LabeledCloud cloud =
      testing::SampleCone(apex, axis, cone.half_angle, 1, 3, 500, 4);
  ASSERT_EQ(cloud.size(), 500u);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = cloud.cloud.positions[i].cast<double>();
    const double l = (p - apex).norm();
    EXPECT_GE(l, 1 - 1e-5);
    EXPECT_LE(l, 3 + 1e-5);
    EXPECT_LE(Distance(cone, p), 1e-5);
    EXPECT_GT(NormalAt(cone, p).dot(cloud.true_normals[i].cast<double>()), 1 - 1e-6);
  }
}

// ---- Parameterize ----------------------------------------------------------------------------

// The development: at every surface point away from the seam, the derivatives of (u, v) along the
// generator and around the axis (unit speed on the surface) are orthonormal, and |(u, v)| is the
// distance from the apex along the surface.
TEST(ConeParameterizeTest, IsALocalIsometryAwayFromTheSeam) {
  int seam_skips = 0, checked = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    RandomStream rng(seed, "cone_test.parameterize");
    const TestCone c = RandomCone(rng, 3 * kDegree, 87 * kDegree);
    const double sin_a = std::sin(c.cone.half_angle);
    for (int q = 0; q < 20; ++q) {
      const double l = Uniform(rng, 0.3, 4), phi = Uniform(rng, 0, 2 * kPi);
      const double h = 1e-5;
      const Eigen::Vector2d du =
          (Parameterize(c.cone, c.At(l + h, phi)) - Parameterize(c.cone, c.At(l - h, phi))) /
          (2 * h);
      const double dphi = h / (l * sin_a);  // unit speed around the axis
      const Eigen::Vector2d dv =
          (Parameterize(c.cone, c.At(l, phi + dphi)) - Parameterize(c.cone, c.At(l, phi - dphi))) /
          (2 * h);
      if (dv.norm() > 10) {  // the two samples straddle the seam
        ++seam_skips;
        continue;
      }
      const std::string where = "seed " + std::to_string(seed) + " query " + std::to_string(q);
      EXPECT_NEAR(du.norm(), 1.0, 1e-6) << where;
      EXPECT_NEAR(dv.norm(), 1.0, 1e-6) << where;
      EXPECT_NEAR(du.dot(dv), 0.0, 1e-6) << where;
      EXPECT_NEAR(Parameterize(c.cone, c.At(l, phi)).norm(), l, 1e-9 * (1 + c.cone.apex.norm()))
          << where;
      ++checked;
    }
  }
  EXPECT_LE(seam_skips, 2);
  EXPECT_GT(checked, 1900);
}

// (u, v) is that of the projection onto the surface: moving along the normal does not change it,
// and the same shape gives the same coordinates.
TEST(ConeParameterizeTest, IsThatOfTheProjection) {
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    RandomStream rng(seed, "cone_test.projection");
    const TestCone c = RandomCone(rng, 3 * kDegree, 87 * kDegree);
    const double l = Uniform(rng, 0.3, 4), phi = Uniform(rng, 0, 2 * kPi);
    const double offset = Uniform(rng, -0.5 * l * std::tan(c.cone.half_angle), 0.5 * l);
    const Eigen::Vector2d on = Parameterize(c.cone, c.At(l, phi));
    const Eigen::Vector2d off = Parameterize(c.cone, c.At(l, phi) + offset * c.Normal(phi));
    EXPECT_LE((on - off).norm(), 1e-9 * (1 + c.cone.apex.norm())) << "seed " << seed;
    const Cone copy = c.cone;
    EXPECT_EQ(Parameterize(copy, c.At(l, phi)), on);
  }
  // Behind the apex the projection is the apex itself.
  const TestCone c = MakeCone({1, 1, 1}, {0, 1, 0}, 30 * kDegree);
  EXPECT_LE(Parameterize(c.cone, c.cone.apex - 2 * c.cone.axis).norm(), 1e-12);
}

// ---- RefitCone -------------------------------------------------------------------------------

TEST(RefitConeTest, RecoversTheConeExactlyFromNoiseFreeSamples) {
  for (uint64_t seed = 0; seed < 50; ++seed) {
    RandomStream rng(seed, "cone_test.refit_exact");
    const TestCone c = RandomCone(rng, 5 * kDegree, 80 * kDegree);
    std::vector<Eigen::Vector3d> points, normals;
    for (int i = 0; i < 300; ++i) {
      const double phi = Uniform(rng, 0, 2 * kPi);
      points.push_back(c.At(Uniform(rng, 1, 3), phi));
      normals.push_back(c.Normal(phi));
    }
    const Cone initial{c.cone.apex + 0.1 * RandomUnit(rng), Tilt(c.cone.axis, 2 * kDegree, rng),
                       c.cone.half_angle + 2 * kDegree};
    const std::optional<Cone> refit = RefitCone(initial, points, normals);
    ASSERT_TRUE(refit.has_value()) << "seed " << seed;
    const double size = std::max(c.cone.apex.norm(), 3.0);
    EXPECT_LE((refit->apex - c.cone.apex).norm(), 1e-8 * size) << "seed " << seed;
    EXPECT_LE(AngleBetween(refit->axis, c.cone.axis), 1e-8) << "seed " << seed;
    EXPECT_NEAR(refit->half_angle, c.cone.half_angle, 1e-8) << "seed " << seed;
  }
}

struct NoiseCase {
  double sigma;         // noise σ as a fraction of the size (the largest distance from the apex)
  bool half;            // samples on half the circle only
  double apex_margin;   // apex error, as a fraction of the size
  double axis_margin;   // radians
  double angle_margin;  // radians
};

class RefitConeNoiseTest : public ::testing::TestWithParam<NoiseCase> {};

// 3000 samples at ℓ ∈ [1, 3] (size 3) over the whole circle, or a half of it, with Gaussian noise
// along the normals; the start is off by 10 % of the size at the apex, 5° in the axis and 5° in
// the half angle — well beyond the margins, so that returning `initial` fails. The margins are
// about twice the worst error over the 40 seeds: the estimator's own spread, which a half circle
// (the opening and the apex trade off against the tilt) makes about four times wider.
TEST_P(RefitConeNoiseTest, RecoversThePerturbedConeWithMargins) {
  const NoiseCase& param = GetParam();
  const double size = 3.0;
  double worst_apex = 0, worst_axis = 0, worst_angle = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    RandomStream rng(seed, "cone_test.refit_noise");
    const TestCone c = RandomCone(rng, 15 * kDegree, 65 * kDegree);
    testing::LabeledCloud cloud = testing::SampleCone(c.cone.apex, c.cone.axis, c.cone.half_angle,
                                                      1, size, param.half ? 6000 : 3000, seed);
    testing::AddNormalNoise(cloud, param.sigma * size, seed + 1000);
    const bool half = param.half;
    std::vector<Eigen::Vector3d> points, normals;
    for (size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d p = cloud.cloud.positions[i].cast<double>();
      if (half && (p - c.cone.apex).dot(c.e1) < 0) continue;
      points.push_back(p);
      normals.push_back(cloud.true_normals[i].cast<double>());
    }
    const Cone initial{c.cone.apex + 0.1 * size * RandomUnit(rng),
                       Tilt(c.cone.axis, 5 * kDegree, rng),
                       c.cone.half_angle + (seed % 2 == 0 ? 5 : -5) * kDegree};
    const std::optional<Cone> refit = RefitCone(initial, points, normals);
    ASSERT_TRUE(refit.has_value()) << "seed " << seed;
    ASSERT_TRUE(IsValid(*refit)) << "seed " << seed;
    const double apex = (refit->apex - c.cone.apex).norm() / size;
    const double axis = AngleBetween(refit->axis, c.cone.axis);
    const double angle = std::abs(refit->half_angle - c.cone.half_angle);
    EXPECT_LE(apex, param.apex_margin) << "seed " << seed;
    EXPECT_LE(axis, param.axis_margin) << "seed " << seed;
    EXPECT_LE(angle, param.angle_margin) << "seed " << seed;
    worst_apex = std::max(worst_apex, apex);
    worst_axis = std::max(worst_axis, axis);
    worst_angle = std::max(worst_angle, angle);
    // The refit is the least-squares optimum: no worse than the true cone on the same samples
    // (which the parameter margins alone, set by the support's conditioning, cannot tell).
    double refit_cost = 0, true_cost = 0;
    for (const Eigen::Vector3d& p : points) {
      refit_cost += std::pow(Distance(*refit, p), 2);
      true_cost += std::pow(Distance(c.cone, p), 2);
    }
    EXPECT_LE(refit_cost, true_cost * (1 + 1e-9)) << "seed " << seed;
  }
  RecordProperty("worst_apex", std::to_string(worst_apex));
  RecordProperty("worst_axis_deg", std::to_string(worst_axis / kDegree));
  RecordProperty("worst_angle_deg", std::to_string(worst_angle / kDegree));
  std::printf("σ = %.3f: worst apex %.2e of the size, axis %.3f°, half angle %.3f°\n", param.sigma,
              worst_apex, worst_axis / kDegree, worst_angle / kDegree);
}

INSTANTIATE_TEST_SUITE_P(
    Noise, RefitConeNoiseTest,
    ::testing::Values(NoiseCase{0.005, false, 0.004, 0.25 * kDegree, 0.12 * kDegree},
                      NoiseCase{0.02, false, 0.016, 1.0 * kDegree, 0.5 * kDegree},
                      NoiseCase{0.005, true, 0.01, 0.45 * kDegree, 0.4 * kDegree},
                      NoiseCase{0.02, true, 0.04, 1.8 * kDegree, 1.5 * kDegree}));

TEST(RefitConeTest, RejectsDegenerateSupportsAndStarts) {
  const TestCone c = MakeCone({0.5, -1, 2}, {0.2, 0.3, 1}, 30 * kDegree);
  std::vector<Eigen::Vector3d> circle, generator, good;
  for (int i = 0; i < 100; ++i) {
    circle.push_back(c.At(2, 2 * kPi * i / 100));  // cones through one circle: a family
    generator.push_back(c.At(1 + 0.02 * i, 0.7));  // one line: the opening is free
    good.push_back(c.At(1 + 0.02 * i, 2 * kPi * 0.37 * i));
  }
  const Cone initial{c.cone.apex + Eigen::Vector3d(0.05, 0, 0), c.cone.axis, 0.55};
  ASSERT_TRUE(RefitCone(initial, good, {}).has_value());
  EXPECT_FALSE(RefitCone(initial, circle, {}).has_value());
  EXPECT_FALSE(RefitCone(initial, generator, {}).has_value());
  EXPECT_FALSE(RefitCone(initial, std::span(good).first(5), {}).has_value());  // < 6 parameters
  std::vector<Eigen::Vector3d> with_nan = good;
  with_nan[7].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(RefitCone(initial, with_nan, {}).has_value());
  for (double angle : {0.0, -0.1, kPi / 2, 2.0, std::numeric_limits<double>::quiet_NaN()}) {
    EXPECT_FALSE(RefitCone({initial.apex, initial.axis, angle}, good, {}).has_value()) << angle;
  }
  EXPECT_FALSE(RefitCone({initial.apex, Eigen::Vector3d::Zero(), 0.5}, good, {}).has_value());
  EXPECT_FALSE(RefitCone({Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()),
                          c.cone.axis, 0.5},
                         good, {})
                   .has_value());
}

// Supports of other shapes push the solve towards the cone's limits (a cylinder: α → 0 with the
// apex running off; a plane: α → π/2): whatever comes back is a valid cone, never NaN.
TEST(RefitConeTest, OtherShapesGiveNulloptOrAValidCone) {
  const testing::LabeledCloud cylinder =
      testing::SampleCylinder({0, 0, 0}, {0, 0, 1}, 1.0, 3.0, 500, 11);
  const testing::LabeledCloud plane =
      testing::SampleRectangle({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 500, 12);
  const testing::LabeledCloud sphere = testing::SampleSphere({0, 0, 0}, 1.0, 500, 13);
  for (const testing::LabeledCloud* cloud : {&cylinder, &plane, &sphere}) {
    std::vector<Eigen::Vector3d> points;
    for (const Eigen::Vector3f& p : cloud->cloud.positions) points.push_back(p.cast<double>());
    for (const Cone& initial : {Cone{{0, 0, -5}, {0, 0, 1}, 0.2}, Cone{{0, 0, 1}, {0, 0, 1}, 1.3},
                                Cone{{1, 1, 4}, Eigen::Vector3d(0.1, 0.2, -1).normalized(), 0.6}}) {
      const std::optional<Cone> refit = RefitCone(initial, points, {});
      if (refit) {
        EXPECT_TRUE(IsValid(*refit));
      }
    }
  }
}

}  // namespace
}  // namespace primesh::detect
