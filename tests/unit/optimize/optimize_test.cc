// §2.4 against generated ground truth (the true detection, see tests/unit/boundary/true_scenes.h).
#include "primesh/optimize/optimize.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gtest/gtest.h"
#include "tests/testing/benchmark_scenes.h"
#include "tests/unit/boundary/true_scenes.h"

namespace primesh::optimize {
namespace {

using boundary_test::Truth;

OptimizedCurves Optimize(const Truth& t, const boundary::BoundaryCurves& loops, int threads = 2) {
  RunContext context({.threads = threads});
  absl::StatusOr<OptimizedCurves> curves = OptimizeBoundaries(
      t.cloud.cloud, t.estimates, t.detection, loops, OptimizeOptions{}, context);
  EXPECT_TRUE(curves.ok()) << curves.status();
  return curves.ok() ? *curves : OptimizedCurves{};
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}

class BoxTest : public ::testing::TestWithParam<double> {};

TEST_P(BoxTest, CornersAndEdgesLandOnTheTrueBox) {
  const double noise = GetParam();
  std::vector<detect::Shape> shapes;
  testing::LabeledCloud box = boundary_test::UnitBox(3, &shapes);
  const Truth t = boundary_test::Prepare(std::move(box), shapes, noise, 4);
  const double sigma = noise * std::sqrt(3.0);
  const boundary::BoundaryCurves loops = boundary_test::Find(t);
  const OptimizedCurves curves = Optimize(t, loops);
  ASSERT_EQ(curves.curves.size(), loops.loops.size());

  // The energy never rises between relabellings.
  for (size_t k = 1; k < curves.energy.size(); ++k) {
    const bool relabeled = std::find(curves.relabeled_after.begin(), curves.relabeled_after.end(),
                                     static_cast<int>(k - 1)) != curves.relabeled_after.end();
    if (!relabeled) {
      EXPECT_LE(curves.energy[k], curves.energy[k - 1]) << "iteration " << k;
    }
  }

  std::vector<double> raw, optimized;
  int corners = 0;
  for (size_t c = 0; c < curves.curves.size(); ++c) {
    const Curve& curve = curves.curves[c];
    for (const Eigen::Vector3d& p : loops.loops[c].points) {
      raw.push_back(boundary_test::BoxEdgeDistance(p));
    }
    for (size_t k = 0; k < curve.points.size(); ++k) {
      const Eigen::Vector3d& p = curve.points[k];
      optimized.push_back(boundary_test::BoxEdgeDistance(p));
      if (curve.kinds[k] == PointKind::kCorner) {
        ++corners;
        double to_corner = std::numeric_limits<double>::infinity();
        for (int m = 0; m < 8; ++m) {
          const Eigen::Vector3d corner(m & 1, (m >> 1) & 1, (m >> 2) & 1);
          to_corner = std::min(to_corner, (p - corner).norm());
        }
        EXPECT_LT(to_corner, 3.0 * sigma) << "curve " << c << " point " << k;
      }
      if (curve.kinds[k] != PointKind::kRegular) {
        for (int j : curve.adjacent[k]) {
          EXPECT_LT(detect::Distance(shapes[j], p), 3.0 * sigma);
        }
        EXPECT_LT(detect::Distance(shapes[curve.primitive], p), 3.0 * sigma);
      }
    }
  }
  EXPECT_GE(corners, 8) << "every box corner seen from at least one face";
  EXPECT_LT(Mean(optimized), 0.7 * Mean(raw)) << "closer to the true edges than the raw loops";
}

INSTANTIATE_TEST_SUITE_P(Noise, BoxTest, ::testing::Values(0.005, 0.02));

// Every intersection point of a face is a point of the neighbouring face's curve too, exactly.
TEST_P(BoxTest, NeighbouringFacesShareTheirEdgePoints) {
  std::vector<detect::Shape> shapes;
  testing::LabeledCloud box = boundary_test::UnitBox(3, &shapes);
  const Truth t = boundary_test::Prepare(std::move(box), shapes, GetParam(), 4);
  const OptimizedCurves curves = Optimize(t, boundary_test::Find(t));
  size_t intersections = 0, shared = 0;
  for (const Curve& c : curves.curves) {
    for (size_t k = 0; k < c.points.size(); ++k) {
      if (c.kinds[k] != PointKind::kIntersection) continue;
      ++intersections;
      for (const Curve& other : curves.curves) {
        if (other.primitive != c.adjacent[k][0]) continue;
        if (std::find(other.points.begin(), other.points.end(), c.points[k]) !=
            other.points.end()) {
          ++shared;
          break;
        }
      }
    }
  }
  EXPECT_GT(intersections, 100u);
  EXPECT_EQ(shared, intersections);
}

TEST(OptimizeTest, CylinderFootIsSharedWithThePlane) {
  const Truth t = boundary_test::Prepare(
      boundary_test::CylinderOnPlane(11),
      {detect::Plane{{0, 0, 1}, 0}, detect::Cylinder{{0, 0, 0}, {0, 0, 1}, 0.3}}, 0.003, 12);
  const OptimizedCurves curves = Optimize(t, boundary_test::Find(t));
  // The cylinder's bottom rim: its intersection points are points of the plane's loop too.
  std::vector<Eigen::Vector3d> plane_points;
  for (const Curve& c : curves.curves) {
    if (c.primitive == 0) plane_points.insert(plane_points.end(), c.points.begin(), c.points.end());
  }
  size_t intersections = 0, shared = 0;
  for (const Curve& c : curves.curves) {
    if (c.primitive != 1) continue;
    for (size_t k = 0; k < c.points.size(); ++k) {
      if (c.kinds[k] != PointKind::kIntersection) continue;
      ++intersections;
      EXPECT_EQ(c.adjacent[k], std::vector<int>{0});
      EXPECT_LT(std::abs(c.points[k].z()), 1e-9);
      EXPECT_NEAR(c.points[k].head<2>().norm(), 0.3, 1e-9);
      shared +=
          std::find(plane_points.begin(), plane_points.end(), c.points[k]) != plane_points.end();
    }
  }
  EXPECT_GT(intersections, 20u);
  EXPECT_EQ(shared, intersections) << "every foot point is the plane's too, exactly";
}

// The opening's edge and the pane's lie within reach of each other but on parallel planes: no
// point is an intersection point (before: both loops were labelled intersections of the other
// plane along their whole length and pulled halfway between the two, on neither), and each loop
// stays on its own plane.
TEST(OptimizeTest, ParallelPlanesNearEachOtherShareNoEdge) {
  constexpr double kDepth = 0.02;
  const Truth t = boundary_test::Prepare(
      boundary_test::WallWithRecessedPane(kDepth, 21),
      {detect::Plane{{0, 0, 1}, 0}, detect::Plane{{0, 0, 1}, kDepth}}, 0.0, 22);
  const boundary::BoundaryCurves loops = boundary_test::Find(t);
  // Within reach: the pane's loop lies closer than 2 ε to the opening's.
  float epsilon = std::numeric_limits<float>::infinity();
  for (const boundary::BoundaryLoop& l : loops.loops) {
    for (float r : l.radius) epsilon = std::min(epsilon, r);
  }
  ASSERT_GT(2.0 * epsilon, kDepth);
  const OptimizedCurves curves = Optimize(t, loops);
  size_t points = 0;
  for (const Curve& c : curves.curves) {
    const double z = c.primitive == 0 ? 0.0 : -kDepth;
    for (size_t k = 0; k < c.points.size(); ++k) {
      ++points;
      EXPECT_EQ(c.kinds[k], PointKind::kRegular) << "curve of shape " << c.primitive;
      EXPECT_NEAR(c.points[k].z(), z, 0.1 * kDepth);
    }
  }
  EXPECT_GT(points, 50u);
}

// The CAD part at 1 % noise: each through hole's rim comes within 2 ε of the plate's left or
// right face (10 mm; ε about 6.5 mm), and the plate's faces do meet, along the plate's edge. A
// rim point within reach of both the hole's wall and that face is no corner, as the three shapes
// share no point; before, it was moved onto their least-squares compromise and then pulled to the
// plate's edge, a spike across the plate face.
TEST(OptimizeTest, HoleRimsNearThePlatesEdgeStayOnTheirRims) {
  const testing::BenchmarkScene part = testing::CadPartScene(100'000, 0.01, 1);
  std::vector<detect::Shape> shapes;
  std::vector<int> plate_faces;
  for (const testing::TrueShape& s : part.shapes) {
    if (s.name == "plate_top" || s.name == "plate_bottom") {
      plate_faces.push_back(static_cast<int>(shapes.size()));
    }
    shapes.push_back(s.shape);
  }
  const Truth t = boundary_test::Prepare(part.points, shapes, 0.0, 1);
  const boundary::BoundaryCurves loops = boundary_test::Find(t);
  const OptimizedCurves curves = Optimize(t, loops);
  float epsilon = 0.0f;
  for (const boundary::BoundaryLoop& l : loops.loops) {
    for (float r : l.radius) epsilon = std::max(epsilon, r);
  }
  size_t rim_points = 0;
  for (const Curve& c : curves.curves) {
    if (c.outer ||
        std::find(plate_faces.begin(), plate_faces.end(), c.primitive) == plate_faces.end()) {
      continue;
    }
    for (const Eigen::Vector3d& p : c.points) {
      ++rim_points;
      EXPECT_LT(boundary_test::CadPartRimDistance(p), epsilon) << "at " << p.transpose();
    }
  }
  EXPECT_GT(rim_points, 100u);
}

TEST(OptimizeTest, SameCurvesForAnyThreadCount) {
  std::vector<detect::Shape> shapes;
  testing::LabeledCloud box = boundary_test::UnitBox(5, &shapes);
  const Truth t = boundary_test::Prepare(std::move(box), shapes, 0.005, 6);
  const boundary::BoundaryCurves loops = boundary_test::Find(t);
  const OptimizedCurves one = Optimize(t, loops, 1), two = Optimize(t, loops, 2);
  ASSERT_EQ(one.curves.size(), two.curves.size());
  for (size_t c = 0; c < one.curves.size(); ++c)
    EXPECT_EQ(one.curves[c].points, two.curves[c].points);
}

TEST(OptimizeTest, NoLoopsGiveNoCurves) {
  std::vector<detect::Shape> shapes;
  testing::LabeledCloud box = boundary_test::UnitBox(5, &shapes);
  const Truth t = boundary_test::Prepare(std::move(box), shapes, 0.005, 6);
  const OptimizedCurves curves = Optimize(t, boundary::BoundaryCurves{});
  EXPECT_TRUE(curves.curves.empty());
}

TEST(OptimizeTest, RejectsBadOptionsAndForeignLoops) {
  OptimizeOptions bad;
  bad.primitive_sigma_factor = 0;
  EXPECT_EQ(bad.Validate().code(), absl::StatusCode::kInvalidArgument);
  std::vector<detect::Shape> shapes;
  testing::LabeledCloud box = boundary_test::UnitBox(5, &shapes);
  const Truth t = boundary_test::Prepare(std::move(box), shapes, 0.005, 6);
  boundary::BoundaryCurves loops;
  loops.loops.push_back({.primitive = 17, .outer = true, .points = {}, .radius = {}, .sigma = {}});
  RunContext context;
  EXPECT_EQ(OptimizeBoundaries(t.cloud.cloud, t.estimates, t.detection, loops, {}, context)
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace primesh::optimize
