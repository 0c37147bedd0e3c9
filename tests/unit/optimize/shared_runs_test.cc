// Shared runs (lib/src/optimize/shared_runs.h) on hand-made curves round a circular hole in a
// plane: which points each curve ends up holding.
#include "shared_runs.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "gtest/gtest.h"

namespace primesh::optimize::internal {
namespace {

constexpr double kPi = std::numbers::pi;

// The plane z = 0 (primitive 0) with a hole of radius 1 round the z axis, whose wall is
// primitives 1 and 2 (the same cylinder twice: a wall split between two shapes).
detect::Detection HoleInPlane() {
  detect::Detection d;
  d.primitives.push_back({detect::Plane{{0, 0, 1}, 0}, 0, 0.0});
  for (int k = 0; k < 2; ++k) {
    d.primitives.push_back({detect::Cylinder{{0, 0, 0}, {0, 0, 1}, 1.0}, 0, 0.0});
  }
  return d;
}

Eigen::Vector3d OnRim(double angle, double radius = 1.0, double z = 0.0) {
  return {radius * std::cos(angle), radius * std::sin(angle), z};
}

Curve Empty(int primitive, bool outer) {
  Curve c;
  c.primitive = primitive;
  c.outer = outer;
  return c;
}

void Add(Curve& c, const Eigen::Vector3d& p, PointKind kind, std::vector<int> adjacent) {
  c.points.push_back(p);
  c.kinds.push_back(kind);
  c.adjacent.push_back(std::move(adjacent));
}

// A wall's loop: intersection points with the plane from angle `from` to `to`, closed over the
// wall's top (z = 1) by regular points.
Curve WallLoop(int primitive, double from, double to) {
  Curve c = Empty(primitive, true);
  for (int k = 0; k <= 20; ++k) {
    Add(c, OnRim(from + (to - from) * k / 20.0), PointKind::kIntersection, {0});
  }
  for (int k = 20; k >= 0; --k) {
    Add(c, OnRim(from + (to - from) * k / 20.0, 1.0, 1.0), PointKind::kRegular, {});
  }
  return c;
}

double Length(const Curve& c) {
  double length = 0.0;
  for (size_t k = 0; k < c.points.size(); ++k) {
    length += (c.points[(k + 1) % c.points.size()] - c.points[k]).norm();
  }
  return length;
}

// The plane's hole loop runs along one wall for half the rim and along the other for the rest:
// two runs that together are the whole loop. Both are shared; before, a loop that the edits
// covered took the first edit's points alone and lost the other half of the rim.
TEST(ShareRunsTest, RunsAlongTwoNeighboursThatMakeTheWholeLoopAreBothShared) {
  const detect::Detection detection = HoleInPlane();
  Curve hole = Empty(0, false);
  for (int k = 0; k < 40; ++k) {
    Add(hole, OnRim(2 * kPi * k / 40.0), PointKind::kIntersection, {k < 20 ? 1 : 2});
  }
  std::vector<Curve> curves = {hole, WallLoop(1, 0.0, kPi), WallLoop(2, kPi, 2 * kPi)};
  ShareRuns(curves, detection, 0.3);
  EXPECT_NEAR(Length(curves[0]), 2 * kPi, 0.05);
  bool upper = false, lower = false;
  for (const Eigen::Vector3d& p : curves[0].points) {
    EXPECT_NEAR(p.head<2>().norm(), 1.0, 1e-6);
    upper |= p.y() > 0.5, lower |= p.y() < -0.5;
  }
  EXPECT_TRUE(upper && lower);
}

// The plane's hole loop: 40 points along the wall (primitive 1) all round, with point k replaced
// by (p, kind, adjacent) for each of `replaced`.
struct Replaced {
  int k;
  Eigen::Vector3d p;
  PointKind kind;
  std::vector<int> adjacent;
};

Curve HoleAlongTheWall(const std::vector<Replaced>& replaced) {
  Curve hole = Empty(0, false);
  for (int k = 0; k < 40; ++k) Add(hole, OnRim(2 * kPi * k / 40.0), PointKind::kIntersection, {1});
  for (const Replaced& r : replaced) {
    hole.points[r.k] = r.p;
    hole.kinds[r.k] = r.kind;
    hole.adjacent[r.k] = r.adjacent;
  }
  return hole;
}

// `hole` and the wall's foot loop (one run along the plane, the whole loop), shared.
std::vector<Curve> SharedWithTheWall(Curve hole) {
  Curve wall = Empty(1, true);
  for (int k = 0; k < 60; ++k) Add(wall, OnRim(-2 * kPi * k / 60.0), PointKind::kIntersection, {0});
  std::vector<Curve> curves = {std::move(hole), std::move(wall)};
  ShareRuns(curves, HoleInPlane(), 0.3);
  return curves;
}

// The plane's hole loop runs along the wall all round but for two stray boundary points off the
// rim: two stretches along the wall, which are one run, so the loop holds the rim once. Before,
// both went for the wall's one run, one took all of it, the other kept its own points, and the
// loop went round the rim one and a half times.
TEST(ShareRunsTest, StrayPointsDoNotSplitARun) {
  const std::vector<Curve> curves =
      SharedWithTheWall(HoleAlongTheWall({{10, OnRim(kPi / 2, 1.2), PointKind::kRegular, {}},
                                          {30, OnRim(3 * kPi / 2, 1.2), PointKind::kRegular, {}}}));
  EXPECT_NEAR(Length(curves[0]), 2 * kPi, 0.05);
  EXPECT_EQ(curves[0].points.size(), curves[1].points.size());
}

// A corner between two stretches along the same wall stays: the box's corner where the loop of
// one face, slightly out of order there, passes its neighbour's edge on both sides of it.
TEST(ShareRunsTest, ACornerIsNoGapInARun) {
  const Eigen::Vector3d corner = OnRim(kPi / 2);
  const std::vector<Curve> curves =
      SharedWithTheWall(HoleAlongTheWall({{10, corner, PointKind::kCorner, {1, 2}}}));
  EXPECT_NE(std::find(curves[0].points.begin(), curves[0].points.end(), corner),
            curves[0].points.end());
}

// The plane's hole loop runs along the wall but for a stub along another shape; the wall's foot
// loop is its whole loop. The hole's run takes the stretch of the merged rim it spans: before, it
// took the whole rim, went round it and on over the stub (one and a half turns).
TEST(ShareRunsTest, APartOfALoopTakesItsStretchOfAWholeOne) {
  std::vector<Replaced> stub;
  for (int k = 29; k <= 31; ++k) {
    stub.push_back({k, OnRim(2 * kPi * k / 40.0), PointKind::kIntersection, {2}});
  }
  const std::vector<Curve> curves = SharedWithTheWall(HoleAlongTheWall(stub));
  EXPECT_NEAR(Length(curves[0]), 2 * kPi, 0.1);
  for (const Eigen::Vector3d& p : curves[0].points) EXPECT_NEAR(p.head<2>().norm(), 1.0, 1e-6);
}

}  // namespace
}  // namespace primesh::optimize::internal
