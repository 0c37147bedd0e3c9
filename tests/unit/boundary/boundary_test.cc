// §2.3 against generated ground truth: the detection is the true one (true shapes, true labels),
// so that these tests judge the boundary step alone.
#include "primesh/boundary/boundary.h"

#include <algorithm>
#include <cmath>
#include <variant>

#include "gtest/gtest.h"
#include "tests/testing/benchmark_scenes.h"
#include "tests/testing/generators.h"
#include "tests/unit/boundary/true_scenes.h"

namespace primesh::boundary {
namespace {

using testing::LabeledCloud;
using namespace boundary_test;

struct LoopCount {
  int outer = 0, holes = 0;
};

std::vector<LoopCount> CountPerShape(const BoundaryCurves& c, size_t shapes) {
  std::vector<LoopCount> count(shapes);
  for (const BoundaryLoop& loop : c.loops) {
    (loop.outer ? count[loop.primitive].outer : count[loop.primitive].holes)++;
  }
  return count;
}

// Distance from p to the boundary of the axis-aligned rectangle [x0, x1] × [y0, y1] in 2D.
double RectangleEdgeDistance(double x, double y, double x0, double x1, double y0, double y1) {
  const double dx = std::max({x0 - x, 0.0, x - x1}), dy = std::max({y0 - y, 0.0, y - y1});
  if (dx > 0 || dy > 0) return std::hypot(dx, dy);
  return std::min({x - x0, x1 - x, y - y0, y1 - y});
}

class BoxTest : public ::testing::TestWithParam<double> {};

TEST_P(BoxTest, EachFaceHasOneOuterLoopAlongItsEdges) {
  std::vector<detect::Shape> shapes;
  LabeledCloud box = UnitBox(3, &shapes);
  const Truth t = Prepare(std::move(box), shapes, GetParam(), 4);
  const BoundaryCurves curves = Find(t);
  const std::vector<LoopCount> count = CountPerShape(curves, shapes.size());
  for (size_t f = 0; f < shapes.size(); ++f) {
    EXPECT_EQ(count[f].outer, 1) << "face " << f;
    EXPECT_EQ(count[f].holes, 0) << "face " << f;
  }
  // The raw loops run inside the faces' blurred edges: within a few sampling radii.
  for (const BoundaryLoop& loop : curves.loops) {
    for (size_t k = 0; k < loop.points.size(); ++k) {
      EXPECT_LT(BoxEdgeDistance(loop.points[k]), 4.0 * loop.radius[k]);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Noise, BoxTest, ::testing::Values(0.005, 0.02));

TEST(BoundaryTest, PlaneWithTwoHolesHasOneOuterLoopAndTwoHoles) {
  LabeledCloud plate = testing::SampleRectangle({0, 0, 0}, {3, 0, 0}, {0, 2, 0}, 30000, 7);
  LabeledCloud kept;
  auto in_hole = [](const Eigen::Vector3f& p) {
    return (p.x() > 0.5 && p.x() < 1.2 && p.y() > 0.6 && p.y() < 1.4) ||
           (p.x() > 1.8 && p.x() < 2.5 && p.y() > 0.5 && p.y() < 1.0);
  };
  for (size_t k = 0; k < plate.size(); ++k) {
    if (in_hole(plate.cloud.positions[k])) continue;
    kept.cloud.positions.push_back(plate.cloud.positions[k]);
    kept.true_normals.push_back(plate.true_normals[k]);
    kept.true_sigma.push_back(plate.true_sigma[k]);
    kept.label.push_back(0);
    kept.is_outlier.push_back(0);
  }
  const Truth t = Prepare(kept, {detect::Plane{{0, 0, 1}, 0}}, 0.002, 8);
  const BoundaryCurves curves = Find(t);
  const std::vector<LoopCount> count = CountPerShape(curves, 1);
  EXPECT_EQ(count[0].outer, 1);
  EXPECT_EQ(count[0].holes, 2);
  for (const BoundaryLoop& loop : curves.loops) {
    for (size_t k = 0; k < loop.points.size(); ++k) {
      const Eigen::Vector3d& p = loop.points[k];
      const double d = std::min({RectangleEdgeDistance(p.x(), p.y(), 0, 3, 0, 2),
                                 RectangleEdgeDistance(p.x(), p.y(), 0.5, 1.2, 0.6, 1.4),
                                 RectangleEdgeDistance(p.x(), p.y(), 1.8, 2.5, 0.5, 1.0)});
      EXPECT_LT(d, 3.0 * loop.radius[k]);
    }
  }
}

TEST(BoundaryTest, CylinderStandingOnAPlaneHasTwoBandLoops) {
  const Truth t = Prepare(
      CylinderOnPlane(11),
      {detect::Plane{{0, 0, 1}, 0}, detect::Cylinder{{0, 0, 0}, {0, 0, 1}, 0.3}}, 0.003, 12);
  const BoundaryCurves curves = Find(t);
  const std::vector<LoopCount> count = CountPerShape(curves, 2);
  EXPECT_EQ(count[1].outer, 2) << "the cylinder's bottom and top rims";
  EXPECT_EQ(count[1].holes, 0);
  EXPECT_EQ(count[0].outer, 1) << "the plate's rim";
  EXPECT_EQ(count[0].holes, 1) << "round the cylinder's foot";
  for (const BoundaryLoop& loop : curves.loops) {
    if (loop.primitive != 1) continue;
    double z = 0;
    for (const Eigen::Vector3d& p : loop.points) z += p.z();
    z /= static_cast<double>(loop.points.size());
    EXPECT_TRUE(std::abs(z) < 0.1 || std::abs(z - 1.2) < 0.1) << "rim at mean height " << z;
  }
}

// The pipe rack scanned from one station, with its true shapes and labels: each pipe is seen
// from one side, its boundary runs along the silhouettes (where the scan grazes it and its points
// thin out) and past the supports in front of it, and the candidates close no loop round it
// (before: pipe_b1, 11 856 points, had no loop and so no region; in a whole reconstruction of
// the scene three of its six detected pipes, 18 % of the reference, had none). The unrolled
// outline of their points stands in: every pipe gets an outer loop on its cylinder.
TEST(BoundaryTest, EveryScannedPipeGetsAnOuterLoop) {
  const testing::BenchmarkScene scene = testing::PipeRackScene(200'000, 1);
  std::vector<detect::Shape> shapes;
  for (const testing::TrueShape& s : scene.shapes) shapes.push_back(s.shape);
  const Truth t = Prepare(scene.points, shapes, 0.0, 2);
  const BoundaryCurves c = Find(t);
  const std::vector<LoopCount> count = CountPerShape(c, shapes.size());
  std::vector<size_t> points(shapes.size(), 0);
  for (int32_t label : t.detection.labels) {
    if (label >= 0) ++points[label];
  }
  int pipes = 0;
  for (size_t i = 0; i < shapes.size(); ++i) {
    if (!std::holds_alternative<detect::Cylinder>(shapes[i]) || points[i] < 1000) continue;
    ++pipes;
    EXPECT_GE(count[i].outer, 1) << scene.shapes[i].name << " (" << points[i] << " points)";
  }
  EXPECT_GE(pipes, 4);
  for (const BoundaryLoop& loop : c.loops) {
    const detect::Shape& shape = shapes[loop.primitive];
    if (!std::holds_alternative<detect::Cylinder>(shape)) continue;
    for (const Eigen::Vector3d& p : loop.points) {
      EXPECT_LT(std::abs(detect::SignedDistance(shape, p)), 1e-9);
    }
  }
}

// The CAD part at 1 % noise with its true shapes and labels: ε (about 6.5 mm) is so wide against
// the through holes (r 15) that the plate's rim points see the far rim and no sector test finds
// the holes; the plate faces still get them, from the holes' cylinders, on the true rims.
TEST(BoundaryTest, PlateFacesGetTheHolesTheirWallsBound) {
  for (uint64_t seed : {1, 2}) {
    const testing::BenchmarkScene part = testing::CadPartScene(100'000, 0.01, seed);
    std::vector<detect::Shape> shapes;
    int top = -1, bottom = -1;
    for (const testing::TrueShape& s : part.shapes) {
      if (s.name == "plate_top") top = static_cast<int>(shapes.size());
      if (s.name == "plate_bottom") bottom = static_cast<int>(shapes.size());
      shapes.push_back(s.shape);
    }
    ASSERT_GE(top, 0);
    ASSERT_GE(bottom, 0);
    const Truth t = Prepare(part.points, shapes, 0.0, seed);
    const BoundaryCurves curves = Find(t);
    const std::vector<LoopCount> count = CountPerShape(curves, shapes.size());
    EXPECT_EQ(count[bottom].holes, 2) << "seed " << seed;
    EXPECT_EQ(count[top].holes, 3) << "seed " << seed << ": two holes and the fillet's foot";
    for (const BoundaryLoop& loop : curves.loops) {
      if (loop.outer || (loop.primitive != top && loop.primitive != bottom)) continue;
      for (size_t k = 0; k < loop.points.size(); ++k) {
        const Eigen::Vector3d& p = loop.points[k];
        EXPECT_LT(CadPartRimDistance(p), loop.radius[k])
            << "seed " << seed << " at " << p.transpose();
      }
    }
  }
}

TEST(BoundaryTest, SameLoopsForAnyThreadCount) {
  std::vector<detect::Shape> shapes;
  LabeledCloud box = UnitBox(5, &shapes);
  const Truth t = Prepare(std::move(box), shapes, 0.005, 6);
  const BoundaryCurves one = Find(t, 1), two = Find(t, 2);
  ASSERT_EQ(one.loops.size(), two.loops.size());
  for (size_t l = 0; l < one.loops.size(); ++l) {
    EXPECT_EQ(one.loops[l].primitive, two.loops[l].primitive);
    EXPECT_EQ(one.loops[l].points, two.loops[l].points);
  }
}

TEST(BoundaryTest, NoShapesGiveNoLoops) {
  std::vector<detect::Shape> shapes;
  LabeledCloud box = UnitBox(5, &shapes);
  Truth t = Prepare(std::move(box), shapes, 0.005, 6);
  t.detection.primitives.clear();
  t.detection.labels.assign(t.cloud.size(), -1);
  const BoundaryCurves curves = Find(t);
  EXPECT_TRUE(curves.loops.empty());
}

TEST(BoundaryTest, RejectsBadOptionsAndMismatchedInputs) {
  BoundaryOptions bad;
  bad.sectors = 2;
  EXPECT_EQ(bad.Validate().code(), absl::StatusCode::kInvalidArgument);
  std::vector<detect::Shape> shapes;
  LabeledCloud box = UnitBox(5, &shapes);
  Truth t = Prepare(std::move(box), shapes, 0.005, 6);
  t.detection.labels.pop_back();
  RunContext context;
  EXPECT_EQ(FindBoundaries(t.cloud.cloud, t.estimates, t.detection, {}, context).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace primesh::boundary
