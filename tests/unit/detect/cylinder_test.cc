// The cylinder of shapes.h: exact fits from two oriented points (axis_point the foot of the
// perpendicular from the origin, a canonical axis sign), the rejection rules, distances and
// normals inside and outside, the unrolling parameterisation, and the geometric refit's accuracy
// against σ/√n.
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

using shape_test::AngleBetweenLines;
using shape_test::LogUniform;
using shape_test::RandomFrame;
using shape_test::RandomGaussian;
using shape_test::RandomSign;
using shape_test::RandomUnit;

constexpr double kPi = std::numbers::pi;
constexpr int kTrials = 200;

// A random cylinder with its own (not the library's) frame: radii over four decades, the axis a
// few radii from the origin.
struct RandomCylinder {
  Cylinder cylinder;
  Eigen::Vector3d e1, e2;

  explicit RandomCylinder(RandomStream& rng) {
    const double radius = LogUniform(rng, 0.01, 100.0);
    const Eigen::Vector3d axis = RandomUnit(rng);
    Eigen::Vector3d point = RandomGaussian(rng, 3.0 * radius);
    point -= point.dot(axis) * axis;
    cylinder = Cylinder{point, axis, radius};
    RandomFrame(axis, rng, &e1, &e2);
  }
  Eigen::Vector3d Radial(double angle) const { return std::cos(angle) * e1 + std::sin(angle) * e2; }
  // The point at `angle` about the axis, `height` along it and `rho` from it.
  Eigen::Vector3d At(double angle, double height, double rho) const {
    return cylinder.axis_point + height * cylinder.axis + rho * Radial(angle);
  }
  Eigen::Vector3d On(double angle, double height) const {
    return At(angle, height, cylinder.radius);
  }
  double Scale() const { return cylinder.radius + cylinder.axis_point.norm(); }
};

bool CanonicalSign(const Eigen::Vector3d& a) {
  return a.z() > 0 || (a.z() == 0 && (a.y() > 0 || (a.y() == 0 && a.x() > 0)));
}

TEST(CylinderTest, TwoOrientedPointsGiveTheCylinderExactly) {
  RandomStream rng(1, "cylinder_test.exact");
  for (int trial = 0; trial < kTrials; ++trial) {
    const RandomCylinder truth(rng);
    const double r = truth.cylinder.radius;
    const double a1 = 2.0 * kPi * rng.UniformDouble();
    double a2;
    do {
      a2 = 2.0 * kPi * rng.UniformDouble();
    } while (std::abs(std::sin(a2 - a1)) < 0.1);  // not (anti)parallel normals
    const std::vector<Eigen::Vector3d> points = {truth.On(a1, 3.0 * r * rng.Normal()),
                                                 truth.On(a2, 3.0 * r * rng.Normal())};
    const std::vector<Eigen::Vector3d> normals = {RandomSign(rng) * truth.Radial(a1),
                                                  RandomSign(rng) * truth.Radial(a2)};
    const std::optional<Cylinder> fit = FitCylinder(points, normals);
    ASSERT_TRUE(fit) << trial;
    const double tolerance = 1e-9 * truth.Scale();
    EXPECT_NEAR(AngleBetweenLines(fit->axis, truth.cylinder.axis), 0.0, 1e-9) << trial;
    EXPECT_NEAR(fit->axis.norm(), 1.0, 1e-12);
    EXPECT_TRUE(CanonicalSign(fit->axis)) << fit->axis.transpose();
    EXPECT_NEAR(fit->radius, r, tolerance) << trial;
    EXPECT_NEAR((fit->axis_point - truth.cylinder.axis_point).norm(), 0.0, tolerance) << trial;
    EXPECT_NEAR(fit->axis_point.dot(fit->axis), 0.0, tolerance) << "the foot from the origin";
    // The order of the points does not matter.
    const std::vector<Eigen::Vector3d> p_swapped = {points[1], points[0]};
    const std::vector<Eigen::Vector3d> n_swapped = {normals[1], normals[0]};
    const std::optional<Cylinder> swapped = FitCylinder(p_swapped, n_swapped);
    ASSERT_TRUE(swapped);
    EXPECT_NEAR((swapped->axis - fit->axis).norm(), 0.0, 1e-12);
    EXPECT_NEAR((swapped->axis_point - fit->axis_point).norm(), 0.0, 1e-12 * truth.Scale());
  }
}

TEST(CylinderTest, ParallelNormalsGiveNullopt) {
  RandomStream rng(2, "cylinder_test.parallel");
  const RandomCylinder truth(rng);
  using V = std::vector<Eigen::Vector3d>;
  const double r = truth.cylinder.radius;
  // Two points on one generator line.
  EXPECT_FALSE(FitCylinder(V{truth.On(0.3, 0.0), truth.On(0.3, 2 * r)},
                           V{truth.Radial(0.3), truth.Radial(0.3)}));
  // Opposite points: antiparallel normals.
  EXPECT_FALSE(FitCylinder(V{truth.On(0.3, 0.0), truth.On(0.3 + kPi, r)},
                           V{truth.Radial(0.3), truth.Radial(0.3 + kPi)}));
  // 1e-6 rad apart.
  EXPECT_FALSE(FitCylinder(V{truth.On(0.3, 0.0), truth.On(0.3 + 1e-6, r)},
                           V{truth.Radial(0.3), truth.Radial(0.3 + 1e-6)}));
  // The same oriented point twice.
  EXPECT_FALSE(FitCylinder(V{truth.On(0.3, 0.0), truth.On(0.3, 0.0)},
                           V{truth.Radial(0.3), truth.Radial(0.3)}));
}

TEST(CylinderTest, OtherDegenerateInputsGiveNullopt) {
  using V = std::vector<Eigen::Vector3d>;
  const Eigen::Vector3d p(1, 2, 3), q(2, 2, 3), x = Eigen::Vector3d::UnitX();
  const Eigen::Vector3d y = Eigen::Vector3d::UnitY();
  EXPECT_FALSE(FitCylinder(V{p, p}, V{x, y}));  // radius 0
  EXPECT_FALSE(FitCylinder(V{p, q}, V{x, Eigen::Vector3d::Zero()}));
  EXPECT_FALSE(FitCylinder(V{p, Eigen::Vector3d(NAN, 0, 0)}, V{x, y}));
  EXPECT_FALSE(
      FitCylinder(V{p, q}, V{x, Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0)}));
  EXPECT_FALSE(FitCylinder(V{p}, V{x}));
  EXPECT_FALSE(FitCylinder(V{p, q, p}, V{x, y, x}));
}

// About the z axis, (0, 0, 0; x) and (1, c, 5; y) have normal lines meeting at (1, 0): the
// distances to that axis are 1 and |c|. The construction keeps ratios up to 1.5.
TEST(CylinderTest, UnequalRadiiBeyondTheFactorGiveNullopt) {
  using V = std::vector<Eigen::Vector3d>;
  const V normals = {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY()};
  auto fit = [&](double c) {
    return FitCylinder(V{Eigen::Vector3d::Zero(), Eigen::Vector3d(1, c, 5)}, normals);
  };
  const std::optional<Cylinder> equal = fit(1.0);
  ASSERT_TRUE(equal);
  EXPECT_NEAR((equal->axis - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
  EXPECT_NEAR((equal->axis_point - Eigen::Vector3d(1, 0, 0)).norm(), 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(equal->radius, 1.0);
  EXPECT_TRUE(fit(1.4));
  EXPECT_TRUE(fit(-0.7));
  EXPECT_FALSE(fit(2.0));
  EXPECT_FALSE(fit(0.5));
}

TEST(CylinderTest, DistanceAndNormalInsideAndOutside) {
  RandomStream rng(3, "cylinder_test.distance");
  for (int trial = 0; trial < kTrials; ++trial) {
    const RandomCylinder truth(rng);
    const double r = truth.cylinder.radius;
    const double angle = 2.0 * kPi * rng.UniformDouble();
    const double rho = 3.0 * r * rng.UniformDouble();
    const Eigen::Vector3d p = truth.At(angle, 10.0 * r * rng.Normal(), rho);
    const double scale = truth.Scale() + 10.0 * r;
    EXPECT_NEAR(Distance(truth.cylinder, p), std::abs(rho - r), 1e-12 * scale);
    if (rho > 1e-3 * r) {
      EXPECT_NEAR((NormalAt(truth.cylinder, p) - truth.Radial(angle)).norm(), 0.0,
                  1e-9 * scale / rho);
    }
    // On the axis: finite, unit and perpendicular to the axis.
    const Eigen::Vector3d on_axis = NormalAt(truth.cylinder, truth.At(0.0, r * rng.Normal(), 0.0));
    EXPECT_NEAR(on_axis.norm(), 1.0, 1e-9);
    EXPECT_NEAR(on_axis.dot(truth.cylinder.axis), 0.0, 1e-6);
  }
}

// The cylinder is developable: (u, v) unrolls it exactly, so the distance in (u, v) between two
// surface points is √((r·Δangle)² + Δheight²) — with Δu taken modulo the period 2π·r across the
// seam — and nearby points keep their chord length.
TEST(CylinderTest, ParameterizeUnrollsTheSurface) {
  RandomStream rng(4, "cylinder_test.parameterize");
  for (int trial = 0; trial < kTrials; ++trial) {
    const RandomCylinder truth(rng);
    const Cylinder& c = truth.cylinder;
    const double r = c.radius;
    const double angle = 2.0 * kPi * rng.UniformDouble(), height = 3.0 * r * rng.Normal();
    const double d_angle = 0.5 * rng.Normal(), d_height = r * rng.Normal();
    const Eigen::Vector3d p = truth.On(angle, height);
    const Eigen::Vector3d q = truth.On(angle + d_angle, height + d_height);
    const Eigen::Vector2d uv_p = Parameterize(c, p), uv_q = Parameterize(c, q);
    const double tolerance = 1e-9 * truth.Scale();
    EXPECT_NEAR(uv_p.y(), height, tolerance) << "height from axis_point";
    double du = uv_q.x() - uv_p.x();
    du -= 2.0 * kPi * r * std::round(du / (2.0 * kPi * r));
    EXPECT_NEAR(du, r * d_angle, tolerance);
    EXPECT_NEAR(uv_q.y() - uv_p.y(), d_height, tolerance);
    EXPECT_GE(uv_p.x(), -kPi * r - tolerance);
    EXPECT_LE(uv_p.x(), kPi * r + tolerance);
    // Nearby (away from the seam): chord ≈ (u, v) distance, to the chord's sagitta.
    const double step = 1e-4;
    const Eigen::Vector3d near = truth.On(angle + step * d_angle, height + step * d_height);
    const Eigen::Vector2d uv_near = Parameterize(c, near);
    if (std::abs(uv_near.x() - uv_p.x()) < kPi * r) {
      EXPECT_NEAR((uv_near - uv_p).norm() / (near - p).norm(), 1.0, 1e-6) << trial;
    }
    // Off the surface: the coordinates of the radial projection.
    const Eigen::Vector3d off = truth.At(angle, height, (0.1 + 2.0 * rng.UniformDouble()) * r);
    EXPECT_NEAR((Parameterize(c, off) - uv_p).norm(), 0.0, tolerance);
    const Cylinder copy = c;
    EXPECT_EQ(Parameterize(copy, p), uv_p);
  }
}

Cylinder Perturbed(const Cylinder& c, double height, RandomStream& rng) {
  Eigen::Vector3d e1, e2;
  RandomFrame(c.axis, rng, &e1, &e2);
  // 3° of tilt about the middle of the support, 5 % of the radius off the axis, 5 % too large.
  const Eigen::Vector3d axis = shape_test::Tilt(c.axis, 3.0 * kPi / 180.0, rng);
  const Eigen::Vector3d middle = c.axis_point + 0.5 * height * c.axis + 0.05 * c.radius * e1;
  return Cylinder{middle - middle.dot(axis) * axis, axis, 1.05 * c.radius};
}

// The distance from the line (point, axis) to x.
double LineDistance(const Eigen::Vector3d& point, const Eigen::Vector3d& axis,
                    const Eigen::Vector3d& x) {
  const Eigen::Vector3d w = x - point;
  return (w - w.dot(axis) * axis).norm();
}

// Refit of a perturbed candidate on n noisy samples of a cylinder of height H = 4r. Over the
// whole circumference the radius has variance σ²/n, the axis at mid-height an offset of variance
// 2σ²/n per direction and a tilt of variance 24σ²/(H²·n) = 1.5σ²/(r²·n) per direction. The
// bounds are ≥ 5 standard deviations; on a half circumference (angle in (−90°, 90°)) the
// parameters are coupled and the bounds are three times wider.
void ExpectRefitWithin(double sigma_fraction, bool half, uint64_t seed) {
  RandomStream rng(seed, "cylinder_test.refit");
  constexpr size_t kCount = 2000;
  for (int trial = 0; trial < 20; ++trial) {
    const RandomCylinder truth(rng);
    const Cylinder& c = truth.cylinder;
    const double height = 4.0 * c.radius;
    const Eigen::Vector3d base = c.axis_point - 0.5 * height * c.axis * rng.UniformDouble();
    testing::LabeledCloud cloud = testing::SampleCylinder(
        base, c.axis, c.radius, height, half ? 2 * kCount : kCount, seed * 100 + trial);
    const double sigma = sigma_fraction * c.radius;
    testing::AddNormalNoise(cloud, sigma, seed * 100 + trial);
    shape_test::Samples s = shape_test::ToDouble(cloud);
    if (half) {
      shape_test::Samples kept;
      for (size_t i = 0; i < s.points.size(); ++i) {
        if (s.normals[i].dot(truth.e1) > 0) {
          kept.points.push_back(s.points[i]);
          kept.normals.push_back(s.normals[i]);
        }
      }
      s = kept;
    }
    const double root_n = std::sqrt(static_cast<double>(s.points.size()));
    const Cylinder initial = Perturbed(c, height, rng);
    const std::optional<Cylinder> fit = RefitCylinder(initial, s.points, s.normals);
    ASSERT_TRUE(fit) << trial;
    const double widen = half ? 3.0 : 1.0;
    EXPECT_GT(fit->axis.dot(initial.axis), 0.0) << "keeps the candidate's axis sign";
    EXPECT_NEAR(fit->axis.norm(), 1.0, 1e-12);
    EXPECT_NEAR(fit->axis_point.dot(fit->axis), 0.0, 1e-9 * truth.Scale()) << "foot";
    EXPECT_LT(AngleBetweenLines(fit->axis, c.axis), widen * 8.0 * sigma / (c.radius * root_n))
        << trial;
    const Eigen::Vector3d middle = base + 0.5 * height * c.axis;
    EXPECT_LT(LineDistance(fit->axis_point, fit->axis, middle), widen * 8.0 * sigma / root_n)
        << trial;
    EXPECT_NEAR(fit->radius, c.radius, widen * 5.0 * sigma / root_n) << trial;
  }
}

TEST(CylinderTest, RefitRecoversTheCylinderFromHalfAPercentNoise) {
  ExpectRefitWithin(0.005, false, 5);
}
TEST(CylinderTest, RefitRecoversTheCylinderFromTwoPercentNoise) {
  ExpectRefitWithin(0.02, false, 6);
}
TEST(CylinderTest, RefitRecoversAHalfCylinderFromHalfAPercentNoise) {
  ExpectRefitWithin(0.005, true, 7);
}
TEST(CylinderTest, RefitRecoversAHalfCylinderFromTwoPercentNoise) {
  ExpectRefitWithin(0.02, true, 8);
}

TEST(CylinderTest, RefitOfNoiseFreePointsIsExact) {
  RandomStream rng(9, "cylinder_test.refit_exact");
  for (int trial = 0; trial < 50; ++trial) {
    const RandomCylinder truth(rng);
    const double r = truth.cylinder.radius;
    std::vector<Eigen::Vector3d> points;
    // A 120° arc of height 2r.
    for (int i = 0; i < 200; ++i) {
      points.push_back(
          truth.On(2.0 * kPi / 3.0 * rng.UniformDouble(), 2.0 * r * rng.UniformDouble()));
    }
    const std::optional<Cylinder> fit =
        RefitCylinder(Perturbed(truth.cylinder, 2.0 * r, rng), points, {});
    ASSERT_TRUE(fit) << trial;
    const double tolerance = 1e-9 * truth.Scale();
    EXPECT_NEAR(AngleBetweenLines(fit->axis, truth.cylinder.axis), 0.0, 1e-9) << trial;
    EXPECT_NEAR((fit->axis_point - truth.cylinder.axis_point).norm(), 0.0, tolerance) << trial;
    EXPECT_NEAR(fit->radius, r, tolerance) << trial;
  }
}

TEST(CylinderTest, RefitOfDegenerateSupportGivesNullopt) {
  const Cylinder initial{Eigen::Vector3d(0.1, 0, 0), Eigen::Vector3d::UnitZ(), 1.0};
  // Points on one line parallel to the axis: every cylinder through the line fits.
  std::vector<Eigen::Vector3d> line;
  for (int i = 0; i < 50; ++i) line.emplace_back(1.0, 0.0, 0.1 * i);
  EXPECT_FALSE(RefitCylinder(initial, line, {}));
  EXPECT_FALSE(
      RefitCylinder(initial, std::vector<Eigen::Vector3d>(10, Eigen::Vector3d(1, 2, 3)), {}));
  std::vector<Eigen::Vector3d> four(line.begin(), line.begin() + 4);
  four[1].x() = -1.0;
  EXPECT_FALSE(RefitCylinder(initial, four, {}));
  std::vector<Eigen::Vector3d> with_nan = line;
  with_nan.emplace_back(0.0, NAN, 1.0);
  EXPECT_FALSE(RefitCylinder(initial, with_nan, {}));
  // Points on one circle: the axis' tilt does not change their distances to first order.
  std::vector<Eigen::Vector3d> circle;
  for (int i = 0; i < 50; ++i) {
    const double a = 2.0 * kPi * i / 50;
    circle.emplace_back(std::cos(a), std::sin(a), 0.0);
  }
  EXPECT_FALSE(RefitCylinder(initial, circle, {}));
  std::vector<Eigen::Vector3d> ring;
  for (int i = 0; i < 50; ++i) {
    const double a = 2.0 * kPi * i / 50;
    ring.emplace_back(std::cos(a), std::sin(a), 0.1 * (i % 5));
  }
  EXPECT_FALSE(RefitCylinder(Cylinder{initial.axis_point, initial.axis, 0.0}, ring, {}));
  EXPECT_FALSE(RefitCylinder(Cylinder{initial.axis_point, Eigen::Vector3d::Zero(), 1.0}, ring, {}));
  EXPECT_TRUE(RefitCylinder(initial, ring, {}));
}

}  // namespace
}  // namespace primesh::detect
