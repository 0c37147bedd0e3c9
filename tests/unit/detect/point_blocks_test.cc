// The runs that support passes skip (lib/src/detect/point_blocks.h): never a run holding a point
// within its tolerance of the shape, and most runs far from it.
#include "point_blocks.h"

#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "probe.h"

namespace primesh::detect::internal {
namespace {

// Clusters of PointBlocks::kRun points (so that each run is one cluster) round random centres in
// [−2, 2]³, every point within 0.3 of its centre, tolerances in [0.01, 0.2].
WorkingSet Clusters(size_t clusters, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<float> tolerance(0.01f, 0.2f);
  WorkingSet ws;
  for (size_t c = 0; c < clusters; ++c) {
    const Eigen::Vector3d center(2.0 * unit(rng), 2.0 * unit(rng), 2.0 * unit(rng));
    for (uint32_t i = 0; i < PointBlocks::kRun; ++i) {
      Eigen::Vector3d offset(unit(rng), unit(rng), unit(rng));
      if (offset.norm() > 1.0) offset.normalize();
      ws.position.push_back(center + 0.3 * offset);
      ws.normal.push_back(Eigen::Vector3d::UnitZ());
      ws.tolerance.push_back(tolerance(rng));
    }
  }
  return ws;
}

std::vector<Shape> SomeShapes() {
  const Eigen::Vector3d tilted = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  return {Plane{tilted, -0.2}, Sphere{{0.5, -0.4, 0.1}, 1.1},
          Cylinder{{0.1, 0.2, 0.0}, tilted, 0.7},
          Cone{{-0.5, 0.3, -1.0}, Eigen::Vector3d::UnitZ(), 0.6},
          Torus{{0.0, 0.0, 0.3}, tilted, 1.2, 0.4}};
}

TEST(PointBlocksTest, NoRunWithAPointWithinItsToleranceIsSkipped) {
  for (uint64_t seed = 1; seed <= 5; ++seed) {
    const WorkingSet ws = Clusters(200, seed);
    const PointBlocks blocks(ws);
    ASSERT_EQ(blocks.size(), 200u);
    for (const Shape& shape : SomeShapes()) {
      const Probe<Shape> probe(shape);
      size_t near = 0, skipped = 0;
      for (size_t b = 0; b < blocks.size(); ++b) {
        const bool may = blocks.MayReach(probe, b);
        skipped += may ? 0 : 1;
        for (uint32_t i = blocks.begin(b); i < blocks.end(b); ++i) {
          if (Distance(shape, ws.position[i]) >= ws.tolerance[i]) continue;
          ++near;
          ASSERT_TRUE(may) << "seed " << seed << ", shape " << shape.index() << ", point " << i;
        }
      }
      // The test means something: points near every shape, and runs it cannot reach.
      EXPECT_GT(near, 50u) << shape.index();
      EXPECT_GT(skipped, blocks.size() / 4) << shape.index();
    }
  }
}

// A spindle torus's distance inside its lemon is not the Euclidean one: no run is skipped.
TEST(PointBlocksTest, ASpindleTorusSkipsNothing) {
  const WorkingSet ws = Clusters(50, 7);
  const PointBlocks blocks(ws);
  const Probe<Torus> probe(Torus{{0.0, 0.0, 0.0}, Eigen::Vector3d::UnitZ(), 0.5, 0.8});
  for (size_t b = 0; b < blocks.size(); ++b) EXPECT_TRUE(blocks.MayReach(probe, b));
}

}  // namespace
}  // namespace primesh::detect::internal
