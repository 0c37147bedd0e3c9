// The connectivity bitmap and the implicit octree of local sampling.
#include "bitmap.h"

#include <algorithm>

#include "gtest/gtest.h"
#include "octree.h"
#include "primesh/cloud/spatial_order.h"
#include "primesh/core/random.h"

namespace primesh::detect::internal {
namespace {

// A filled rectangle of points spaced `step` apart.
void Patch(double u0, double v0, double w, double h, double step,
           std::vector<Eigen::Vector2d>& out) {
  for (double u = u0; u < u0 + w; u += step) {
    for (double v = v0; v < v0 + h; v += step) out.emplace_back(u, v);
  }
}

TEST(LargestComponentTest, KeepsTheLargerOfTwoSeparatedPatches) {
  std::vector<Eigen::Vector2d> uv;
  Patch(0, 0, 1, 1, 0.05, uv);  // 400 points
  const size_t small_begin = uv.size();
  Patch(3, 0, 0.5, 0.5, 0.05, uv);  // 100 points, 2 units away
  const std::vector<uint32_t> c = LargestComponent(uv, CellGrid(0.1, {0, 0}));
  EXPECT_EQ(c.size(), small_begin);
  EXPECT_TRUE(std::all_of(c.begin(), c.end(), [&](uint32_t i) { return i < small_begin; }));
  EXPECT_TRUE(std::is_sorted(c.begin(), c.end()));
}

TEST(LargestComponentTest, AGapNarrowerThanACellDoesNotSplit) {
  std::vector<Eigen::Vector2d> uv;
  Patch(0, 0, 1, 1, 0.05, uv);
  Patch(1.08, 0, 0.5, 1, 0.05, uv);  // 0.08 gap, cells of 0.1
  EXPECT_EQ(LargestComponent(uv, CellGrid(0.1, {0, 0})).size(), uv.size());
}

TEST(LargestComponentTest, ThePeriodJoinsAcrossTheSeam) {
  // Two strips at both ends of a period of 6: one component when wrapped, two otherwise.
  std::vector<Eigen::Vector2d> uv;
  Patch(0.0, 0, 0.5, 1, 0.05, uv);
  Patch(5.45, 0, 0.5, 1, 0.05, uv);
  EXPECT_EQ(LargestComponent(uv, CellGrid(0.1, {6.0, 0})).size(), uv.size());
  EXPECT_LT(LargestComponent(uv, CellGrid(0.1, {0, 0})).size(), uv.size());
}

TEST(OccupiedCellsTest, NearMeansTheSameOrANeighbourCell) {
  std::vector<Eigen::Vector2d> uv;
  Patch(0, 0, 1, 1, 0.05, uv);
  const OccupiedCells cells(uv, CellGrid(0.1, {0, 0}));
  EXPECT_TRUE(cells.Near({0.5, 0.5}));
  EXPECT_TRUE(cells.Near({1.05, 0.5}));
  EXPECT_FALSE(cells.Near({1.35, 0.5}));
}

TEST(MortonOctreeTest, CellsMatchBruteForce) {
  RandomStream rng(3, "octree_test");
  std::vector<Eigen::Vector3f> points(3000);
  for (auto& p : points) {
    p = Eigen::Vector3f(rng.UniformDouble(), rng.UniformDouble(), 0.3 * rng.UniformDouble());
  }
  std::vector<uint64_t> codes = cloud::MortonCodes(points);
  std::sort(codes.begin(), codes.end());
  const MortonOctree octree(codes);
  for (int level : {0, 1, 3, 6, 21}) {
    for (uint32_t i = 0; i < codes.size(); i += 97) {
      const auto [first, last] = octree.Cell(i, level);
      const int shift = 3 * (MortonOctree::kMaxLevel - level);
      auto prefix = [&](uint64_t c) { return shift >= 64 ? 0 : c >> shift; };
      ASSERT_LE(first, i);
      ASSERT_GT(last, i);
      for (uint32_t j = 0; j < codes.size(); ++j) {
        ASSERT_EQ(prefix(codes[j]) == prefix(codes[i]), j >= first && j < last)
            << "level " << level << " i " << i << " j " << j;
      }
    }
  }
}

}  // namespace
}  // namespace primesh::detect::internal
