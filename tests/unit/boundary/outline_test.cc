// The fallback outlines (lib/src/boundary/outline.h) against known regions: a 4 × 2 rectangle
// with a 1 × 0.5 rectangular hole, in a plane tilted out of every axis, a cylinder patch and cone
// regions.
#include "outline.h"

#include <cmath>
#include <random>

#include "gtest/gtest.h"

namespace primesh::boundary::internal {
namespace {

struct Region {
  detect::Plane plane;
  Eigen::Vector3d origin, u, v;  // unit in-plane directions
  ShapePoints points;
};

bool InHole(double s, double t) { return s > 1.5 && s < 2.5 && t > 0.75 && t < 1.25; }

Region RectangleWithHole(double spacing) {
  Region r;
  const Eigen::Vector3d n = Eigen::Vector3d(0.3, -0.2, 1.0).normalized();
  r.u = n.unitOrthogonal();
  r.v = n.cross(r.u);
  r.origin = Eigen::Vector3d(0.5, -1.0, 2.0);
  r.plane = {n, -n.dot(r.origin)};
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> jitter(-0.3 * spacing, 0.3 * spacing);
  for (double s = 0; s <= 4.0; s += spacing) {
    for (double t = 0; t <= 2.0; t += spacing) {
      const double a = std::clamp(s + jitter(rng), 0.0, 4.0),
                   b = std::clamp(t + jitter(rng), 0.0, 2.0);
      if (InHole(a, b)) continue;
      r.points.position.push_back(r.origin + a * r.u + b * r.v);
      r.points.normal.push_back(n);
      r.points.radius.push_back(static_cast<float>(1.5 * spacing));
      r.points.sigma.push_back(0.0f);
    }
  }
  return r;
}

// Distance in the plane from (s, t) to the boundary of the rectangle [0, w] × [0, h] shifted by
// (s0, t0).
double ToRectangleEdge(double s, double t, double s0, double t0, double w, double h) {
  const double ds = std::max({s0 - s, s - (s0 + w), 0.0}),
               dt = std::max({t0 - t, t - (t0 + h), 0.0});
  const double outside = std::hypot(ds, dt);
  if (outside > 0.0) return outside;
  return std::min({s - s0, s0 + w - s, t - t0, t0 + h - t});
}

TEST(PlaneOutlineTest, OuterBoundaryAndHoleFollowTheRegion) {
  const double spacing = 0.02;
  const Region r = RectangleWithHole(spacing);
  const double cell = 2.0 * 1.5 * spacing;
  const std::vector<OutlineLoop> loops = PlaneOutline(r.plane, r.points, 2.0, 10);
  ASSERT_EQ(loops.size(), 2u);
  int outer = 0;
  for (const OutlineLoop& loop : loops) {
    ASSERT_GE(loop.points.size(), 10u);
    double area = 0.0, worst = 0.0;
    for (size_t k = 0; k < loop.points.size(); ++k) {
      const Eigen::Vector3d& p = loop.points[k];
      EXPECT_NEAR(r.plane.normal.dot(p) + r.plane.d, 0.0, 1e-9);
      const double s = (p - r.origin).dot(r.u), t = (p - r.origin).dot(r.v);
      worst = std::max(worst, loop.outer ? ToRectangleEdge(s, t, 0, 0, 4, 2)
                                         : ToRectangleEdge(s, t, 1.5, 0.75, 1, 0.5));
      const Eigen::Vector3d& q = loop.points[(k + 1) % loop.points.size()];
      area += (p - r.origin).cross(q - r.origin).dot(r.plane.normal);
    }
    area *= 0.5;
    // Within about a cell of the true edges, the outer counter-clockwise about the normal (the
    // points on its left), the hole clockwise, enclosing the true areas within a cell's band.
    EXPECT_LT(worst, 1.5 * cell) << (loop.outer ? "outer" : "hole");
    if (loop.outer) {
      ++outer;
      EXPECT_NEAR(area, 8.0, 12.0 * cell);
    } else {
      EXPECT_NEAR(area, -0.5, 3.0 * cell);
    }
  }
  EXPECT_EQ(outer, 1);
}

TEST(PlaneOutlineTest, NoPointsGiveNoLoops) {
  Region r = RectangleWithHole(0.05);
  r.points = {};
  EXPECT_TRUE(PlaneOutline(r.plane, r.points, 2.0, 10).empty());
}

// A patch of the cylinder of radius 0.5 about the z axis, angles 0.8π … 1.2π (across the ±π of
// atan2, where a naive unrolling would cut it in two) and heights 0 … 2, with outward normals:
// one outer loop, on the cylinder, within about a cell of the patch's border in the unrolled
// surface, counter-clockwise about the normal. Round the whole axis there is no such outline.
TEST(CylinderOutlineTest, PatchAcrossTheAngleSeamHasOneOuterLoop) {
  const detect::Cylinder cylinder{{0, 0, 0}, {0, 0, 1}, 0.5};
  const double spacing = 0.02, cell = 2.0 * 1.5 * spacing;
  auto sample = [&](double from, double to) {
    ShapePoints points;
    for (double a = from; a <= to; a += spacing / cylinder.radius) {
      for (double h = 0; h <= 2.0; h += spacing) {
        const Eigen::Vector3d radial(std::cos(a), std::sin(a), 0);
        points.position.push_back(cylinder.radius * radial + Eigen::Vector3d(0, 0, h));
        points.normal.push_back(radial);
        points.radius.push_back(static_cast<float>(1.5 * spacing));
        points.sigma.push_back(0.0f);
      }
    }
    return points;
  };
  const double from = 0.8 * M_PI, to = 1.2 * M_PI;
  const std::vector<OutlineLoop> loops = CylinderOutline(cylinder, sample(from, to), 2.0, 10);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_TRUE(loops[0].outer);
  double worst = 0.0, turning = 0.0;
  const std::vector<Eigen::Vector3d>& p = loops[0].points;
  for (size_t k = 0; k < p.size(); ++k) {
    EXPECT_NEAR(p[k].head<2>().norm(), cylinder.radius, 1e-9);
    double a = std::atan2(p[k].y(), p[k].x());
    if (a < 0) a += 2.0 * M_PI;
    worst = std::max(worst, ToRectangleEdge(cylinder.radius * a, p[k].z(), cylinder.radius * from,
                                            0.0, cylinder.radius * (to - from), 2.0));
    // About the outward normal at the patch's middle (−x): counter-clockwise seen from outside.
    const Eigen::Vector3d& q = p[(k + 1) % p.size()];
    turning += (p[k] - Eigen::Vector3d(-0.5, 0, 1)).cross(q - p[k]).dot(-Eigen::Vector3d::UnitX());
  }
  EXPECT_LT(worst, 1.5 * cell);
  EXPECT_GT(turning, 0.0);
  EXPECT_TRUE(CylinderOutline(cylinder, sample(0.0, 2.0 * M_PI), 2.0, 10).empty());
}

// Points on the cone with spacing about `spacing` along generators and round the axis, at
// distances rho_min … rho_max from the axis and angles from … to about it, with outward normals.
ShapePoints ConePoints(const detect::Cone& cone, double rho_min, double rho_max, double from,
                       double to, double spacing) {
  ShapePoints points;
  const Eigen::Vector3d e0 = cone.axis.unitOrthogonal(), e1 = cone.axis.cross(e0);
  const double sin_a = std::sin(cone.half_angle), cos_a = std::cos(cone.half_angle);
  for (double rho = rho_min; rho <= rho_max; rho += spacing * sin_a) {
    for (double a = from; a < to; a += spacing / rho) {
      const Eigen::Vector3d radial = std::cos(a) * e0 + std::sin(a) * e1;
      points.position.push_back(cone.apex + (rho * cos_a / sin_a) * cone.axis + rho * radial);
      points.normal.push_back(cos_a * radial - sin_a * cone.axis);
      points.radius.push_back(static_cast<float>(1.5 * spacing));
      points.sigma.push_back(0.0f);
    }
  }
  return points;
}

// Twice the signed area of the loop seen along −axis: positive when it runs counter-clockwise
// about the cone's outward normal, whose component along the axis is −sin α.
double TurnAboutNormal(const detect::Cone& cone, const std::vector<Eigen::Vector3d>& p) {
  double area = 0.0;
  for (size_t k = 0; k < p.size(); ++k) {
    area += (p[k] - cone.apex).cross(p[(k + 1) % p.size()] - cone.apex).dot(-cone.axis);
  }
  return area;
}

// A ceiling a scanner's range bias bent into a cone of 80° round the station, with its blind
// spot round the apex: an annulus round the axis whose two loops both wind round it, so both
// bound the band (outer), each within about a cell of its circle and each with the points on its
// left — the rim counter-clockwise about the normal, the blind spot's edge clockwise.
TEST(ConeOutlineTest, CeilingRoundTheApexIsABandOfTwoLoops) {
  const detect::Cone cone{{0, 0, 2}, {0, 0, -1}, 80.0 * M_PI / 180.0};
  const double spacing = 0.02, cell = 2.0 * 1.5 * spacing;
  const double inner = 0.3, outer = 2.0;
  const std::vector<OutlineLoop> loops =
      ConeOutline(cone, ConePoints(cone, inner, outer, 0.0, 2.0 * M_PI, spacing), 2.0, 10);
  ASSERT_EQ(loops.size(), 2u);
  int rims = 0, spots = 0;
  for (const OutlineLoop& loop : loops) {
    EXPECT_TRUE(loop.outer);
    double rho_sum = 0.0, worst = 0.0;
    for (const Eigen::Vector3d& p : loop.points) {
      EXPECT_LT(detect::Distance(cone, p), 1e-9);
      rho_sum += p.head<2>().norm();
    }
    const bool rim = rho_sum / static_cast<double>(loop.points.size()) > 1.0;
    for (const Eigen::Vector3d& p : loop.points) {
      worst = std::max(worst, std::abs(p.head<2>().norm() - (rim ? outer : inner)));
    }
    EXPECT_LT(worst, 1.5 * cell) << (rim ? "rim" : "blind spot");
    if (rim) {
      ++rims;
      EXPECT_GT(TurnAboutNormal(cone, loop.points), 0.0);
    } else {
      ++spots;
      EXPECT_LT(TurnAboutNormal(cone, loop.points), 0.0);
    }
  }
  EXPECT_EQ(rims, 1);
  EXPECT_EQ(spots, 1);
}

// A patch on one side of a cone of 30° (a quarter turn): one outer loop, which does not wind round
// the axis, counter-clockwise about the normal.
TEST(ConeOutlineTest, PatchOnOneSideHasOneOuterLoop) {
  const detect::Cone cone{{1, -1, 3}, Eigen::Vector3d(1, 1, -4).normalized(), M_PI / 6};
  const std::vector<OutlineLoop> loops =
      ConeOutline(cone, ConePoints(cone, 0.5, 1.5, 0.0, 0.5 * M_PI, 0.02), 2.0, 10);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_TRUE(loops[0].outer);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : loops[0].points) {
    EXPECT_LT(detect::Distance(cone, p), 1e-9);
    centroid += p;
  }
  centroid /= static_cast<double>(loops[0].points.size());
  double turn = 0.0;
  const std::vector<Eigen::Vector3d>& p = loops[0].points;
  for (size_t k = 0; k < p.size(); ++k) {
    turn +=
        (p[k] - centroid).cross(p[(k + 1) % p.size()] - p[k]).dot(detect::NormalAt(cone, centroid));
  }
  EXPECT_GT(turn, 0.0);
}

}  // namespace
}  // namespace primesh::boundary::internal
