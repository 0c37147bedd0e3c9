// The fallback outlines (lib/src/boundary/outline.h) against known regions: a 4 × 2 rectangle
// with a 1 × 0.5 rectangular hole, in a plane tilted out of every axis, and a cylinder patch.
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

}  // namespace
}  // namespace primesh::boundary::internal
