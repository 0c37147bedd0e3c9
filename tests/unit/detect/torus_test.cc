// The torus of shapes.h against ground truth: exact recovery from noise-free minimal sets (ring
// and spindle tori), Distance and NormalAt against a brute-force nearest point of the surface,
// the documented metric of Parameterize, refits on noisy samples from a perturbed start, and
// nullopt (never NaN) for degenerate or inconsistent input.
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

// The angle between two axes, whose sign is immaterial.
double AxisAngle(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::min(AngleBetween(a, b), AngleBetween(a, -b));
}

// A torus with the tests' own frame, for exact surface points in double precision:
// X(θ, ψ) = center + (R + r·cos ψ)·radial(θ) + r·sin ψ·axis.
struct TestTorus {
  Torus torus;
  Eigen::Vector3d e1, e2;

  double R() const { return torus.major_radius; }
  double r() const { return torus.minor_radius; }
  Eigen::Vector3d Radial(double theta) const { return std::cos(theta) * e1 + std::sin(theta) * e2; }
  Eigen::Vector3d Normal(double theta, double psi) const {  // away from the centre circle
    return std::cos(psi) * Radial(theta) + std::sin(psi) * torus.axis;
  }
  Eigen::Vector3d At(double theta, double psi) const {
    return torus.center + R() * Radial(theta) + r() * Normal(theta, psi);
  }
  // The documented surface keeps |ψ| ≤ ψ_max, where R + r·cos ψ ≥ 0 (all of it for a ring torus).
  double MaxPsi() const { return r() <= R() ? kPi : std::acos(-R() / r()); }
};

TestTorus MakeTorus(const Eigen::Vector3d& center, const Eigen::Vector3d& axis, double major,
                    double minor) {
  TestTorus t{{center, axis.normalized(), major, minor}, {}, {}};
  t.e1 = ground_truth::AnyPerpendicular(t.torus.axis);
  t.e2 = t.torus.axis.cross(t.e1);
  return t;
}

// Major radius in [1, 2]·scale, minor/major in [lo, hi].
TestTorus RandomTorus(RandomStream& rng, double lo, double hi, double scale = 1.0) {
  // One draw per statement: the order of a call's arguments is unspecified.
  const Eigen::Vector3d center = RandomPoint(rng, 10);
  const Eigen::Vector3d axis = RandomUnit(rng);
  const double major = scale * Uniform(rng, 1, 2);
  const double minor = major * Uniform(rng, lo, hi);
  return MakeTorus(center, axis, major, minor);
}

Eigen::Vector3d Tilt(const Eigen::Vector3d& axis, double angle, RandomStream& rng) {
  const Eigen::Vector3d perpendicular = axis.cross(RandomUnit(rng)).normalized();
  return Eigen::AngleAxisd(angle, perpendicular) * axis;
}

bool IsValid(const Torus& t) {
  return t.center.allFinite() && t.axis.allFinite() && std::abs(t.axis.norm() - 1.0) < 1e-9 &&
         t.major_radius > 0.0 && t.minor_radius > 0.0 && std::isfinite(t.major_radius) &&
         std::isfinite(t.minor_radius);
}

void ExpectRecovered(const Torus& fit, const TestTorus& truth, double tolerance,
                     const std::string& where) {
  const double size = std::max(truth.torus.center.norm(), truth.R() + truth.r());
  EXPECT_LE((fit.center - truth.torus.center).norm(), tolerance * size) << where;
  EXPECT_LE(AxisAngle(fit.axis, truth.torus.axis), tolerance) << where;
  EXPECT_NEAR(fit.major_radius, truth.R(), tolerance * size) << where;
  EXPECT_NEAR(fit.minor_radius, truth.r(), tolerance * size) << where;
}

// Four oriented points spread around the axis (θ about a quarter turn apart) and around the tube
// (ψ a quarter turn apart, in random order, within |ψ| ≤ max_psi), with random normal signs.
void SpreadMinimalSet(const TestTorus& t, RandomStream& rng, double max_psi, Eigen::Vector3d* p,
                      Eigen::Vector3d* n) {
  int order[4] = {0, 1, 2, 3};
  for (int i = 3; i > 0; --i) std::swap(order[i], order[rng.UniformIndex(i + 1)]);
  const double theta0 = Uniform(rng, 0, 2 * kPi);
  for (int i = 0; i < 4; ++i) {
    const double theta = theta0 + kPi / 2 * i + Uniform(rng, -0.4, 0.4);
    const double psi = -max_psi + (order[i] + Uniform(rng, 0.1, 0.9)) * max_psi / 2;
    p[i] = t.At(theta, psi);
    n[i] = (rng.UniformDouble() < 0.5 ? 1.0 : -1.0) * t.Normal(theta, psi);
  }
}

// ---- FitTorus ---------------------------------------------------------------------------------

TEST(FitTorusTest, RecoversRandomRingToriExactlyFromFourOrientedPoints) {
  for (uint64_t seed = 0; seed < 500; ++seed) {
    RandomStream rng(seed, "torus_test.fit_ring");
    const double scale = std::exp(Uniform(rng, std::log(0.1), std::log(10.0)));
    const TestTorus t = RandomTorus(rng, 0.1, 0.9, scale);
    Eigen::Vector3d p[4], n[4];
    SpreadMinimalSet(t, rng, kPi, p, n);
    const std::optional<Torus> fit = FitTorus(p, n);
    ASSERT_TRUE(fit.has_value()) << "seed " << seed;
    ExpectRecovered(*fit, t, 1e-8, "seed " + std::to_string(seed));
  }
}

TEST(FitTorusTest, RecoversRandomSpindleToriExactly) {
  for (uint64_t seed = 0; seed < 300; ++seed) {
    RandomStream rng(seed, "torus_test.fit_spindle");
    const TestTorus t = RandomTorus(rng, 1.1, 1.8);
    Eigen::Vector3d p[4], n[4];
    SpreadMinimalSet(t, rng, t.MaxPsi() - 0.2, p, n);
    const std::optional<Torus> fit = FitTorus(p, n);
    ASSERT_TRUE(fit.has_value()) << "seed " << seed;
    ExpectRecovered(*fit, t, 1e-8, "seed " + std::to_string(seed));
  }
}

// Minimal sets drawn anywhere on the torus, as RANSAC draws them (also close together, also
// nearly on one parallel): nearly all are recovered, and none is recovered wrongly.
TEST(FitTorusTest, RecoversNearlyAllUnconstrainedMinimalSets) {
  int recovered = 0, rejected = 0;
  const int kSets = 2000;
  for (uint64_t seed = 0; seed < kSets; ++seed) {
    RandomStream rng(seed, "torus_test.fit_any");
    const TestTorus t = RandomTorus(rng, 0.2, 0.8);
    // Half of the sets from a patch of a quarter turn in θ and ψ (an octree cell's draw).
    const double spread = seed % 2 == 0 ? 2 * kPi : kPi / 2;
    const double theta0 = Uniform(rng, 0, 2 * kPi), psi0 = Uniform(rng, 0, 2 * kPi);
    Eigen::Vector3d p[4], n[4];
    for (int i = 0; i < 4; ++i) {
      const double theta = theta0 + spread * rng.UniformDouble();
      const double psi = psi0 + spread * rng.UniformDouble();
      p[i] = t.At(theta, psi);
      n[i] = t.Normal(theta, psi);
    }
    const std::optional<Torus> fit = FitTorus(p, n);
    if (!fit) {
      ++rejected;
      continue;
    }
    ASSERT_TRUE(IsValid(*fit)) << "seed " << seed;
    // Ill-conditioned draws lose digits, but a returned torus must be the torus.
    ExpectRecovered(*fit, t, 1e-5, "seed " + std::to_string(seed));
    ++recovered;
  }
  std::printf("unconstrained minimal sets: %d recovered, %d rejected\n", recovered, rejected);
  EXPECT_GE(recovered, kSets * 98 / 100);
}

TEST(FitTorusTest, RejectsDegenerateMinimalSets) {
  const TestTorus t = MakeTorus({1, 2, 3}, {0.3, 0.2, 1}, 2.0, 0.7);
  const double theta[4] = {0.1, 1.7, 3.3, 4.8}, psi[4] = {0.3, 2.0, 3.6, 5.1};
  std::vector<Eigen::Vector3d> p, n;
  for (int i = 0; i < 4; ++i) {
    p.push_back(t.At(theta[i], psi[i]));
    n.push_back(t.Normal(theta[i], psi[i]));
  }
  ASSERT_TRUE(FitTorus(p, n).has_value());
  auto fit = [](std::vector<Eigen::Vector3d> points, std::vector<Eigen::Vector3d> normals) {
    return FitTorus(points, normals);
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // Sizes.
  EXPECT_FALSE(fit({p[0], p[1], p[2]}, {n[0], n[1], n[2]}));
  EXPECT_FALSE(fit({p[0], p[1], p[2], p[3], p[0]}, {n[0], n[1], n[2], n[3], n[0]}));
  EXPECT_FALSE(fit(p, {n[0], n[1], n[2]}));
  // Non-finite or zero input.
  EXPECT_FALSE(fit({p[0], p[1], {0, nan, 0}, p[3]}, n));
  EXPECT_FALSE(fit(p, {n[0], n[1], n[2], {nan, 0, 0}}));
  EXPECT_FALSE(fit(p, {n[0], Eigen::Vector3d::Zero(), n[2], n[3]}));
  // Coincident points.
  EXPECT_FALSE(fit({p[0], p[0], p[0], p[0]}, n));
  // Four points on one parallel circle: their normal lines meet in one point of the axis.
  {
    std::vector<Eigen::Vector3d> q, m;
    for (int i = 0; i < 4; ++i) {
      q.push_back(t.At(theta[i], 0.8));
      m.push_back(t.Normal(theta[i], 0.8));
    }
    EXPECT_FALSE(fit(q, m));
  }
  // Four points on one meridian: their normal lines are coplanar.
  {
    std::vector<Eigen::Vector3d> q, m;
    for (int i = 0; i < 4; ++i) {
      q.push_back(t.At(1.0, psi[i]));
      m.push_back(t.Normal(1.0, psi[i]));
    }
    EXPECT_FALSE(fit(q, m));
  }
  // A sphere (normal lines through its centre), a plane (parallel normals), a cylinder.
  {
    std::vector<Eigen::Vector3d> sphere_p, sphere_n, plane_p, plane_n, cyl_p, cyl_n;
    for (int i = 0; i < 4; ++i) {
      const Eigen::Vector3d d = t.Normal(theta[i], psi[i]);
      sphere_p.push_back(Eigen::Vector3d(1, 1, 1) + 2 * d);
      sphere_n.push_back(d);
      plane_p.push_back(Eigen::Vector3d(theta[i], psi[i] * psi[i], 0));
      plane_n.push_back(Eigen::Vector3d::UnitZ());
      const Eigen::Vector3d radial(std::cos(theta[i]), std::sin(theta[i]), 0);
      cyl_p.push_back(radial + Eigen::Vector3d(0, 0, psi[i]));
      cyl_n.push_back(radial);
    }
    EXPECT_FALSE(fit(sphere_p, sphere_n));
    EXPECT_FALSE(fit(plane_p, plane_n));
    EXPECT_FALSE(fit(cyl_p, cyl_n));
  }
}

// Oriented points that no torus fits. Turning one normal (within its meridian, out of it), moving
// one point off the surface or mixing two tori leaves sets that some other torus may still fit
// within the gate (four oriented points are 12 conditions on 7 parameters, and the gate is looser
// than the detector's α on purpose): whatever is returned must reproduce its set within the gate.
// Two normals 90° apart at one point no torus reproduces within 45°: always nullopt.
TEST(FitTorusTest, ReturnsOnlyToriThatReproduceTheirSet) {
  const char* kNames[] = {"meridian 60°",    "meridian 90°", "out of meridian 60°",
                          "point off 1.5 r", "two tori",     "one point, normals 90° apart"};
  for (int kind = 0; kind < 6; ++kind) {
    int rejected = 0, total = 0;
    for (uint64_t seed = 0; seed < 400; ++seed) {
      RandomStream rng(seed, "torus_test.inconsistent");
      const TestTorus t = RandomTorus(rng, 0.3, 0.7);
      Eigen::Vector3d p[4], n[4];
      SpreadMinimalSet(t, rng, kPi, p, n);
      const Eigen::Vector3d tangent = t.torus.axis.cross(p[2] - t.torus.center).normalized();
      switch (kind) {
        case 0:
          n[2] = Eigen::AngleAxisd(60 * kDegree, tangent) * n[2];
          break;
        case 1:
          n[2] = Eigen::AngleAxisd(90 * kDegree, tangent) * n[2];
          break;
        case 2:
          n[2] = Eigen::AngleAxisd(60 * kDegree, tangent.cross(n[2])) * n[2];
          break;
        case 3:
          p[2] += 1.5 * t.r() * n[2];
          break;
        case 4: {
          const TestTorus other =
              MakeTorus(t.torus.center + Eigen::Vector3d(0.5, 0.1, -0.2),
                        Tilt(t.torus.axis, 20 * kDegree, rng), 1.3 * t.R(), 0.8 * t.r());
          Eigen::Vector3d q[4], m[4];
          SpreadMinimalSet(other, rng, kPi, q, m);
          p[2] = q[2], n[2] = m[2], p[3] = q[3], n[3] = m[3];
          break;
        }
        default:
          p[3] = p[2];
          n[3] = Eigen::AngleAxisd(90 * kDegree, tangent) * n[2];
          break;
      }
      const std::optional<Torus> fit = FitTorus(p, n);
      ++total;
      if (!fit) {
        ++rejected;
        continue;
      }
      ASSERT_TRUE(IsValid(*fit));
      for (int i = 0; i < 4; ++i) {
        EXPECT_LE(Distance(*fit, p[i]), 0.5 * fit->minor_radius * (1 + 1e-9))
            << kNames[kind] << ", seed " << seed;
        EXPECT_GE(std::abs(NormalAt(*fit, p[i]).dot(n[i])), std::cos(45 * kDegree) - 1e-9)
            << kNames[kind] << ", seed " << seed;
      }
    }
    std::printf("inconsistent sets, %s: %d of %d rejected\n", kNames[kind], rejected, total);
    if (kind == 5) {
      EXPECT_EQ(rejected, total);
    }
  }
}

// The gate is loose enough for noisy minimal sets, as RANSAC draws them from a scan: normals off
// by a few degrees, points off by a fraction of the tube's radius.
TEST(FitTorusTest, AcceptsNoisyConsistentSets) {
  for (double normal_noise : {2.0, 5.0, 10.0}) {
    int accepted = 0, close = 0;
    const int kSets = 1000;
    for (uint64_t seed = 0; seed < kSets; ++seed) {
      RandomStream rng(seed, "torus_test.noisy_sets");
      const TestTorus t = RandomTorus(rng, 0.2, 0.8);
      Eigen::Vector3d p[4], n[4];
      SpreadMinimalSet(t, rng, kPi, p, n);
      for (int i = 0; i < 4; ++i) {
        p[i] += 0.02 * t.r() * rng.Normal() * n[i];
        n[i] = Tilt(n[i], normal_noise * kDegree * std::abs(rng.Normal()), rng);
      }
      const std::optional<Torus> fit = FitTorus(p, n);
      if (!fit) continue;
      ++accepted;
      close += AxisAngle(fit->axis, t.torus.axis) < 10 * kDegree &&
               std::abs(fit->major_radius - t.R()) < 0.2 * t.R() &&
               std::abs(fit->minor_radius - t.r()) < 0.2 * t.r();
    }
    std::printf("normal noise %.0f°: %d of %d accepted, %d close to the torus\n", normal_noise,
                accepted, kSets, close);
    // Seeded floors a little under what the construction achieves (99.9/98.9/97.2 % accepted,
    // 97/87/71 % close), so that a less robust construction fails.
    const double accept_floor = normal_noise < 3 ? 0.99 : normal_noise < 6 ? 0.97 : 0.94;
    const double close_floor = normal_noise < 3 ? 0.95 : normal_noise < 6 ? 0.83 : 0.65;
    EXPECT_GE(accepted, accept_floor * kSets) << normal_noise;
    EXPECT_GE(close, close_floor * kSets) << normal_noise;
  }
}

// Random and nearly degenerate oriented quadruples: nullopt or a valid torus passing the
// documented gate, never NaN.
TEST(FitTorusTest, NeverReturnsNonFiniteTori) {
  int accepted = 0;
  for (uint64_t seed = 0; seed < 20000; ++seed) {
    RandomStream rng(seed, "torus_test.fuzz");
    Eigen::Vector3d p[4], n[4];
    for (int i = 0; i < 4; ++i) {
      p[i] = RandomPoint(rng, 0.5) + Eigen::Vector3d::Constant(0.5);
      n[i] = RandomUnit(rng);
    }
    const double tiny = std::pow(10.0, -Uniform(rng, 3, 15));
    switch (seed % 4) {
      case 1:  // a sphere's oriented points, slightly disturbed
        for (int i = 0; i < 4; ++i) {
          n[i] = RandomUnit(rng);
          p[i] = n[i];
          n[i] = (n[i] + tiny * RandomUnit(rng)).normalized();
        }
        break;
      case 2: {  // one parallel circle of a torus, slightly disturbed
        const TestTorus t = RandomTorus(rng, 0.2, 0.8);
        const double psi = Uniform(rng, 0, 2 * kPi);
        for (int i = 0; i < 4; ++i) {
          const double theta = Uniform(rng, 0, 2 * kPi);
          p[i] = t.At(theta, psi + tiny * rng.Normal());
          n[i] = t.Normal(theta, psi);
        }
        break;
      }
      case 3:  // nearly coincident points
        for (int i = 1; i < 4; ++i) p[i] = p[0] + tiny * RandomUnit(rng);
        break;
      default:
        break;
    }
    const std::optional<Torus> fit = FitTorus(p, n);
    if (!fit) continue;
    ++accepted;
    ASSERT_TRUE(IsValid(*fit)) << "seed " << seed;
    for (int i = 0; i < 4; ++i) {
      EXPECT_LE(Distance(*fit, p[i]), 0.5 * fit->minor_radius * (1 + 1e-6) + 1e-9)
          << "seed " << seed;
    }
  }
  EXPECT_GT(accepted, 100);  // the accepted path is exercised, too
}

// ---- Distance, NormalAt --------------------------------------------------------------------

// The nearest point by brute force. A ring torus in (θ, ψ), both periodic, has no singular
// points. A spindle torus's surface ends at the two cusps on the axis, where every θ gives the
// same point (a search stuck there cannot find θ): two polar charts around the cusps,
// (x, y) ↦ θ = atan2(y, x), ψ = ±(ψ_max − min(|(x, y)|, ψ_max)), each covering a half.
struct BruteTruth {
  double distance;
  double theta, psi;
  bool at_cusp;
};

BruteTruth NearestOnTorus(const TestTorus& t, const Eigen::Vector3d& p) {
  if (t.r() <= t.R()) {
    auto surface = [&](double theta, double psi) { return t.At(theta, psi); };
    const NearestSample s =
        BruteForceNearest(surface, p, {0, 2 * kPi, true}, {0, 2 * kPi, true}, 128);
    return {s.distance, s.s, s.t, false};
  }
  const double max_psi = t.MaxPsi();
  BruteTruth best{std::numeric_limits<double>::infinity(), 0, 0, false};
  for (double sign : {1.0, -1.0}) {
    auto psi_of = [&](double x, double y) {
      return sign * (max_psi - std::min(std::hypot(x, y), max_psi));
    };
    auto surface = [&](double x, double y) { return t.At(std::atan2(y, x), psi_of(x, y)); };
    const NearestSample s =
        BruteForceNearest(surface, p, {-max_psi, max_psi, false}, {-max_psi, max_psi, false}, 128);
    if (s.distance < best.distance) {
      best = {s.distance, std::atan2(s.t, s.s), psi_of(s.s, s.t), std::hypot(s.s, s.t) < 1e-3};
    }
  }
  return best;
}

TEST(TorusGeometryTest, DistanceAndNormalMatchTheBruteForceNearestPoint) {
  int normals_checked = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    RandomStream rng(seed, "torus_test.distance");
    const bool spindle = seed % 4 == 3;
    const TestTorus t = spindle ? RandomTorus(rng, 1.1, 2.0) : RandomTorus(rng, 0.1, 0.9);
    const double max_psi = t.MaxPsi();
    for (int q = 0; q < 42; ++q) {
      const int kind = q % 7;
      const double theta = Uniform(rng, 0, 2 * kPi);
      const double psi = Uniform(rng, -max_psi, max_psi);
      const Eigen::Vector3d& a = t.torus.axis;
      Eigen::Vector3d p;
      switch (kind) {
        case 0:  // outside, near the surface
          p = t.At(theta, psi) + Uniform(rng, 0.01, 0.5) * t.r() * t.Normal(theta, psi);
          break;
        case 1:  // inside the tube
          p = t.At(theta, psi) - Uniform(rng, 0.05, 0.95) * t.r() * t.Normal(theta, psi);
          break;
        case 2:  // near the axis (in a spindle torus: in the lemon, or near a cusp)
          p = t.torus.center + Uniform(rng, -1.5, 1.5) * t.r() * a +
              Uniform(rng, 0, 0.3) * t.R() * t.Radial(theta);
          break;
        case 3:  // on the axis (every meridian is nearest)
          p = t.torus.center + Uniform(rng, -2, 2) * t.r() * a;
          break;
        case 4:  // anywhere
          p = t.torus.center + RandomPoint(rng, 6);
          break;
        case 5:  // above or below, over the tube
          p = t.torus.center + t.R() * t.Radial(theta) + Uniform(rng, -3, 3) * t.r() * a;
          break;
        default:  // on the centre circle (every point of the tube circle is nearest)
          p = t.torus.center + t.R() * t.Radial(theta);
          break;
      }
      const BruteTruth truth = NearestOnTorus(t, p);
      const std::string where = "seed " + std::to_string(seed) + " query " + std::to_string(q);
      EXPECT_NEAR(Distance(t.torus, p), truth.distance, 1e-9 * (1 + truth.distance)) << where;
      const Eigen::Vector3d normal = NormalAt(t.torus, p);
      ASSERT_TRUE(normal.allFinite()) << where;
      EXPECT_NEAR(normal.norm(), 1.0, 1e-12) << where;
      if (kind == 3 || kind == 6 || truth.at_cusp) continue;  // no unique nearest point
      auto surface = [&](double th, double ps) { return t.At(th, ps); };
      Eigen::Vector3d expected =
          FiniteDifferenceNormal(surface, truth.theta, truth.psi, 1e-7, 1e-7);
      // Away from the centre circle.
      const Eigen::Vector3d on = t.At(truth.theta, truth.psi);
      if (expected.dot(on - (t.torus.center + t.R() * t.Radial(truth.theta))) < 0) {
        expected = -expected;
      }
      EXPECT_GT(normal.dot(expected), 1 - 1e-8) << where;
      ++normals_checked;
    }
  }
  EXPECT_GT(normals_checked, 900);
}

// Along a surface normal the distance is the offset, on both sides (inside up to the centre
// circle, outside until the line would cross the axis).
TEST(TorusGeometryTest, DistanceIsTheOffsetAlongTheNormal) {
  for (uint64_t seed = 0; seed < 2000; ++seed) {
    RandomStream rng(seed, "torus_test.offset");
    const TestTorus t = RandomTorus(rng, 0.05, 0.95);
    const double theta = Uniform(rng, 0, 2 * kPi), psi = Uniform(rng, 0, 2 * kPi);
    const double offset = Uniform(rng, -0.99 * t.r(), 0.99 * (t.R() - t.r()));
    const Eigen::Vector3d p = t.At(theta, psi) + offset * t.Normal(theta, psi);
    EXPECT_NEAR(Distance(t.torus, p), std::abs(offset), 1e-11 * (1 + t.torus.center.norm()))
        << "seed " << seed;
    EXPECT_GT(NormalAt(t.torus, p).dot(t.Normal(theta, psi)), 1 - 1e-12) << "seed " << seed;
  }
}

// In a spindle torus the inner lemon is not part of the surface: a point on the axis between the
// cusps is nearest to a cusp, not to the other side's tube.
TEST(TorusGeometryTest, SpindleLemonIsNotPartOfTheSurface) {
  const Torus spindle{{0, 0, 0}, {0, 0, 1}, 1.0, 2.0};
  const double cusp = std::sqrt(3.0);
  EXPECT_NEAR(Distance(spindle, {0, 0, 0}), cusp, 1e-15);
  EXPECT_NEAR(Distance(spindle, {0, 0, 0.5}), cusp - 0.5, 1e-15);
  EXPECT_NEAR(Distance(spindle, {0.5, 0, 0}), std::hypot(0.5, cusp), 1e-15);
  // Above the cusp on the axis the tube is nearer (√10 − 2) than the cusp (3 − √3).
  EXPECT_NEAR(Distance(spindle, {0, 0, 3.0}), std::sqrt(10.0) - 2.0, 1e-15);
  EXPECT_NEAR(Distance(spindle, {3.0, 0, 0}), 0.0, 1e-15);  // the outer equator
}

TEST(TorusGeometryTest, SampleTorusLiesOnTheTorusWithItsNormals) {
  for (double minor : {0.4, 1.5}) {  // ring and spindle
    const Eigen::Vector3d center(1, -2, 0.5), axis = Eigen::Vector3d(1, 1, 2).normalized();
    const Torus torus{center, axis, 1.0, minor};
    const testing::LabeledCloud cloud = testing::SampleTorus(center, axis, 1.0, minor, 500, 4);
    ASSERT_EQ(cloud.size(), 500u);
    for (size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d p = cloud.cloud.positions[i].cast<double>();
      EXPECT_LE(Distance(torus, p), 1e-5);
      EXPECT_GT(NormalAt(torus, p).dot(cloud.true_normals[i].cast<double>()), 1 - 1e-6);
    }
  }
}

// ---- Parameterize ----------------------------------------------------------------------------

// v is arc length around the tube from the outer equator; u is arc length on the centre circle:
// along a meridian the map is an isometry, along a parallel it scales by R / (R + r·cos ψ) (what
// shapes.h documents: (major·angle, minor·angle); an isometry at the top and bottom circles).
TEST(TorusParameterizeTest, HasTheDocumentedMetricAwayFromTheSeams) {
  int seam_skips = 0, checked = 0;
  for (uint64_t seed = 0; seed < 100; ++seed) {
    RandomStream rng(seed, "torus_test.parameterize");
    const TestTorus t = RandomTorus(rng, 0.1, 0.9);
    for (int q = 0; q < 20; ++q) {
      const double theta = Uniform(rng, 0, 2 * kPi), psi = Uniform(rng, -3.0, 3.0);
      const double h = 1e-5;
      const double speed = t.R() + t.r() * std::cos(psi);  // |∂X/∂θ|
      const Eigen::Vector2d along_parallel = (Parameterize(t.torus, t.At(theta + h / speed, psi)) -
                                              Parameterize(t.torus, t.At(theta - h / speed, psi))) /
                                             (2 * h);
      const Eigen::Vector2d along_meridian = (Parameterize(t.torus, t.At(theta, psi + h / t.r())) -
                                              Parameterize(t.torus, t.At(theta, psi - h / t.r()))) /
                                             (2 * h);
      if (along_parallel.norm() > 100) {  // straddles the θ seam
        ++seam_skips;
        continue;
      }
      const std::string where = "seed " + std::to_string(seed) + " query " + std::to_string(q);
      EXPECT_NEAR(along_parallel.x(), t.R() / speed, 1e-6) << where;
      EXPECT_NEAR(along_parallel.y(), 0.0, 1e-6) << where;
      EXPECT_NEAR(along_meridian.x(), 0.0, 1e-6) << where;
      EXPECT_NEAR(along_meridian.y(), 1.0, 1e-6) << where;
      // v is r·ψ from the outer equator, in (−π·r, π·r].
      EXPECT_NEAR(Parameterize(t.torus, t.At(theta, psi)).y(), t.r() * psi,
                  1e-9 * (1 + t.torus.center.norm()))
          << where;
      ++checked;
    }
  }
  EXPECT_LE(seam_skips, 2);
  EXPECT_GT(checked, 1900);
}

// u differences are R·Δθ modulo the period 2π·R, (u, v) is that of the projection, the same shape
// gives the same coordinates, and DomainPeriods matches the seams.
TEST(TorusParameterizeTest, IsThatOfTheProjectionAndPeriodic) {
  for (uint64_t seed = 0; seed < 1000; ++seed) {
    RandomStream rng(seed, "torus_test.projection");
    const TestTorus t = RandomTorus(rng, 0.1, 0.9);
    const double theta = Uniform(rng, 0, 2 * kPi), psi = Uniform(rng, 0, 2 * kPi);
    const double dtheta = Uniform(rng, -3, 3);
    const Eigen::Vector2d uv = Parameterize(t.torus, t.At(theta, psi));
    const Eigen::Vector2d moved = Parameterize(t.torus, t.At(theta + dtheta, psi));
    const Eigen::Vector2d periods = DomainPeriods(Shape(t.torus));
    ASSERT_NEAR(periods.x(), 2 * kPi * t.R(), 1e-12);
    ASSERT_NEAR(periods.y(), 2 * kPi * t.r(), 1e-12);
    const double du = std::remainder(moved.x() - uv.x() - t.R() * dtheta, periods.x());
    EXPECT_NEAR(du, 0.0, 1e-9 * (1 + t.torus.center.norm())) << "seed " << seed;
    const double offset = Uniform(rng, -0.9 * t.r(), 0.9 * (t.R() - t.r()));
    const Eigen::Vector2d off =
        Parameterize(t.torus, t.At(theta, psi) + offset * t.Normal(theta, psi));
    EXPECT_LE((off - uv).norm(), 1e-9 * (1 + t.torus.center.norm())) << "seed " << seed;
    const Torus copy = t.torus;
    EXPECT_EQ(Parameterize(copy, t.At(theta, psi)), uv);
    EXPECT_LE(std::abs(uv.x()), kPi * t.R() * (1 + 1e-12));
    EXPECT_LE(std::abs(uv.y()), kPi * t.r() * (1 + 1e-12));
  }
}

// ---- RefitTorus ------------------------------------------------------------------------------

TEST(RefitTorusTest, RecoversTheTorusExactlyFromNoiseFreeSamples) {
  for (uint64_t seed = 0; seed < 50; ++seed) {
    RandomStream rng(seed, "torus_test.refit_exact");
    const TestTorus t = seed % 5 == 4 ? RandomTorus(rng, 1.1, 1.6) : RandomTorus(rng, 0.15, 0.8);
    std::vector<Eigen::Vector3d> points, normals;
    for (int i = 0; i < 400; ++i) {
      const double theta = Uniform(rng, 0, 2 * kPi);
      const double psi = Uniform(rng, -0.95, 0.95) * t.MaxPsi();
      points.push_back(t.At(theta, psi));
      normals.push_back(t.Normal(theta, psi));
    }
    const Torus initial{t.torus.center + 0.05 * t.R() * RandomUnit(rng),
                        Tilt(t.torus.axis, 2 * kDegree, rng), 1.03 * t.R(), 0.95 * t.r()};
    const std::optional<Torus> refit = RefitTorus(initial, points, normals);
    ASSERT_TRUE(refit.has_value()) << "seed " << seed;
    ExpectRecovered(*refit, t, 1e-8, "seed " + std::to_string(seed));
  }
}

struct NoiseCase {
  double sigma;          // noise σ as a fraction of the size R + r
  bool half;             // samples on half the torus (one side of a plane through the axis)
  double center_margin;  // fractions of the size
  double axis_margin;    // radians
  double radius_margin;  // fraction of the size, for both radii
};

class RefitTorusNoiseTest : public ::testing::TestWithParam<NoiseCase> {};

// 3000 samples (6000 before halving) with Gaussian noise along the normals; the start is off by
// 10 % of the size at the centre, 5° in the axis, 10 % in R and 20 % in r — well beyond the
// margins, which are about twice the worst error over the 40 seeds.
TEST_P(RefitTorusNoiseTest, RecoversThePerturbedTorusWithMargins) {
  const NoiseCase& param = GetParam();
  double worst_center = 0, worst_axis = 0, worst_radius = 0;
  for (uint64_t seed = 0; seed < 40; ++seed) {
    RandomStream rng(seed, "torus_test.refit_noise");
    const TestTorus t = RandomTorus(rng, 0.25, 0.6);
    const double size = t.R() + t.r();
    testing::LabeledCloud cloud = testing::SampleTorus(t.torus.center, t.torus.axis, t.R(), t.r(),
                                                       param.half ? 6000 : 3000, seed);
    testing::AddNormalNoise(cloud, param.sigma * size, seed + 1000);
    std::vector<Eigen::Vector3d> points, normals;
    for (size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d p = cloud.cloud.positions[i].cast<double>();
      if (param.half && (p - t.torus.center).dot(t.e1) < 0) continue;
      points.push_back(p);
      normals.push_back(cloud.true_normals[i].cast<double>());
    }
    const Torus initial{t.torus.center + 0.1 * size * RandomUnit(rng),
                        Tilt(t.torus.axis, 5 * kDegree, rng), t.R() * (seed % 2 ? 1.1 : 0.9),
                        t.r() * (seed % 4 < 2 ? 1.2 : 0.8)};
    const std::optional<Torus> refit = RefitTorus(initial, points, normals);
    ASSERT_TRUE(refit.has_value()) << "seed " << seed;
    ASSERT_TRUE(IsValid(*refit)) << "seed " << seed;
    const double center = (refit->center - t.torus.center).norm() / size;
    const double axis = AxisAngle(refit->axis, t.torus.axis);
    const double radius =
        std::max(std::abs(refit->major_radius - t.R()), std::abs(refit->minor_radius - t.r())) /
        size;
    EXPECT_LE(center, param.center_margin) << "seed " << seed;
    EXPECT_LE(axis, param.axis_margin) << "seed " << seed;
    EXPECT_LE(radius, param.radius_margin) << "seed " << seed;
    worst_center = std::max(worst_center, center);
    worst_axis = std::max(worst_axis, axis);
    worst_radius = std::max(worst_radius, radius);
    // The refit is the least-squares optimum: no worse than the true torus on the same samples.
    double refit_cost = 0, true_cost = 0;
    for (const Eigen::Vector3d& p : points) {
      refit_cost += std::pow(Distance(*refit, p), 2);
      true_cost += std::pow(Distance(t.torus, p), 2);
    }
    EXPECT_LE(refit_cost, true_cost * (1 + 1e-9)) << "seed " << seed;
  }
  std::printf("σ = %.3f%s: worst centre %.2e of the size, axis %.3f°, radii %.2e of the size\n",
              param.sigma, param.half ? " (half)" : "", worst_center, worst_axis / kDegree,
              worst_radius);
}

INSTANTIATE_TEST_SUITE_P(Noise, RefitTorusNoiseTest,
                         ::testing::Values(NoiseCase{0.005, false, 0.0012, 0.08 * kDegree, 0.0006},
                                           NoiseCase{0.02, false, 0.0045, 0.3 * kDegree, 0.0025},
                                           NoiseCase{0.005, true, 0.0025, 0.2 * kDegree, 0.0017},
                                           NoiseCase{0.02, true, 0.01, 0.8 * kDegree, 0.007}));

TEST(RefitTorusTest, RejectsDegenerateSupportsAndStarts) {
  const TestTorus t = MakeTorus({0.5, -1, 2}, {0.2, 0.3, 1}, 2.0, 0.6);
  std::vector<Eigen::Vector3d> circle, good;
  for (int i = 0; i < 200; ++i) {
    circle.push_back(t.At(2 * kPi * i / 200, 0.7));  // one parallel: tori through it form a family
    good.push_back(t.At(2 * kPi * 0.377 * i, 2 * kPi * 0.61 * i));
  }
  const Torus initial{t.torus.center + Eigen::Vector3d(0.05, 0, 0), t.torus.axis, 2.1, 0.55};
  ASSERT_TRUE(RefitTorus(initial, good, {}).has_value());
  EXPECT_FALSE(RefitTorus(initial, circle, {}).has_value());
  EXPECT_FALSE(RefitTorus(initial, std::span(good).first(6), {}).has_value());  // < 7 parameters
  std::vector<Eigen::Vector3d> with_nan = good;
  with_nan[7].z() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(RefitTorus(initial, with_nan, {}).has_value());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Torus& bad :
       {Torus{initial.center, initial.axis, 0.0, 0.5}, Torus{initial.center, initial.axis, 2, -1},
        Torus{initial.center, initial.axis, nan, 0.5},
        Torus{initial.center, Eigen::Vector3d::Zero(), 2, 0.5},
        Torus{Eigen::Vector3d::Constant(nan), initial.axis, 2, 0.5}}) {
    EXPECT_FALSE(RefitTorus(bad, good, {}).has_value());
  }
}

// Supports of other shapes push the solve towards the torus's limits (a sphere: R → 0; a plane or
// a cylinder: radii running off): whatever comes back is a valid torus, never NaN.
TEST(RefitTorusTest, OtherShapesGiveNulloptOrAValidTorus) {
  const testing::LabeledCloud cylinder =
      testing::SampleCylinder({0, 0, 0}, {0, 0, 1}, 1.0, 3.0, 500, 11);
  const testing::LabeledCloud plane =
      testing::SampleRectangle({0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 500, 12);
  const testing::LabeledCloud sphere = testing::SampleSphere({0, 0, 0}, 1.0, 500, 13);
  for (const testing::LabeledCloud* cloud : {&cylinder, &plane, &sphere}) {
    std::vector<Eigen::Vector3d> points;
    for (const Eigen::Vector3f& p : cloud->cloud.positions) points.push_back(p.cast<double>());
    for (const Torus& initial :
         {Torus{{0, 0, 0}, {0, 0, 1}, 0.3, 0.8}, Torus{{0, 0, 1}, {1, 0, 0}, 2.0, 0.5},
          Torus{{1, 1, 4}, Eigen::Vector3d(0.1, 0.2, -1).normalized(), 1.0, 1.0}}) {
      const std::optional<Torus> refit = RefitTorus(initial, points, {});
      if (refit) {
        EXPECT_TRUE(IsValid(*refit));
      }
    }
  }
}

}  // namespace
}  // namespace primesh::detect
