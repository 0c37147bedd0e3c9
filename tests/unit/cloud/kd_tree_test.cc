#include "primesh/cloud/kd_tree.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "primesh/core/random.h"
#include "primesh/core/run_context.h"
#include "tests/testing/generators.h"

namespace primesh::cloud {
namespace {

using ::testing::Each;
using ::testing::ElementsAre;
using ::testing::IsEmpty;

constexpr uint32_t kNoIndex = std::numeric_limits<uint32_t>::max();
constexpr float kInf = std::numeric_limits<float>::infinity();

using Points = std::vector<Eigen::Vector3f>;
using IndexDistance = std::pair<uint32_t, float>;

// Summed in x, y, z order, like the tree, so that the brute force agrees with it to the bit.
float SquaredDistance(const Eigen::Vector3f& a, const Eigen::Vector3f& b) {
  float d = 0.0f;
  for (int i = 0; i < 3; ++i) d += (a[i] - b[i]) * (a[i] - b[i]);
  return d;
}

std::vector<IndexDistance> Pairs(const std::vector<Neighbor>& neighbors) {
  std::vector<IndexDistance> out;
  for (const Neighbor& n : neighbors) out.emplace_back(n.index, n.squared_distance);
  return out;
}

// Every point with its squared distance to `query`, sorted by (distance, index).
std::vector<IndexDistance> BruteForceSorted(const Points& points, const Eigen::Vector3f& query) {
  std::vector<IndexDistance> all;
  for (uint32_t i = 0; i < points.size(); ++i)
    all.emplace_back(i, SquaredDistance(query, points[i]));
  std::sort(all.begin(), all.end(), [](const IndexDistance& a, const IndexDistance& b) {
    return std::pair(a.second, a.first) < std::pair(b.second, b.first);
  });
  return all;
}

std::vector<IndexDistance> BruteForceKnn(const Points& points, const Eigen::Vector3f& query,
                                         size_t k) {
  std::vector<IndexDistance> all = BruteForceSorted(points, query);
  all.resize(std::min(k, all.size()));
  return all;
}

std::vector<IndexDistance> BruteForceRadius(const Points& points, const Eigen::Vector3f& query,
                                            float radius) {
  std::vector<IndexDistance> all = BruteForceSorted(points, query);
  std::erase_if(all, [&](const IndexDistance& n) { return n.second > radius * radius; });
  return all;
}

// Overwrites `count` random points with copies of other random points: duplicates (and a few
// triplicates) at arbitrary index order.
void AddDuplicates(Points& points, size_t count, uint64_t seed) {
  RandomStream rng(seed, "kd_tree_test.duplicates");
  for (size_t i = 0; i < count; ++i) {
    points[rng.UniformIndex(points.size())] = points[rng.UniformIndex(points.size())];
  }
}

// Uniform in the unit cube, with duplicates.
Points RandomCloud(size_t count, uint64_t seed) {
  RandomStream rng(seed, "kd_tree_test.cloud");
  Points points(count);
  for (Eigen::Vector3f& p : points) {
    p = Eigen::Vector3f(rng.UniformDouble(), rng.UniformDouble(), rng.UniformDouble());
  }
  AddDuplicates(points, count / 10, seed);
  return points;
}

// The integer lattice {0, …, side − 1}³ in shuffled order: distances are small exact integers, so
// nearly every k-th neighbour is tied with others.
Points ShuffledGrid(int side, uint64_t seed) {
  Points points;
  for (int x = 0; x < side; ++x) {
    for (int y = 0; y < side; ++y) {
      for (int z = 0; z < side; ++z) points.emplace_back(x, y, z);
    }
  }
  RandomStream rng(seed, "kd_tree_test.shuffle");
  for (size_t i = points.size() - 1; i > 0; --i)
    std::swap(points[i], points[rng.UniformIndex(i + 1)]);
  return points;
}

// Some of the points themselves and random points around them.
Points Queries(const Points& points, size_t count, uint64_t seed) {
  RandomStream rng(seed, "kd_tree_test.queries");
  Eigen::AlignedBox3f box;
  for (const Eigen::Vector3f& p : points) box.extend(p);
  Points queries;
  for (size_t i = 0; i < count; ++i) {
    if (i % 2 == 0) {
      queries.push_back(points[rng.UniformIndex(points.size())]);
    } else {
      const Eigen::Vector3f u(rng.UniformDouble(), rng.UniformDouble(), rng.UniformDouble());
      queries.push_back(box.min() - 0.1f * box.sizes() + 1.2f * box.sizes().cwiseProduct(u));
    }
  }
  return queries;
}

void ExpectKnnMatchesBruteForce(const Points& points, const Points& queries,
                                const std::vector<size_t>& ks) {
  const KdTree tree(points);
  std::vector<Neighbor> nn;
  for (size_t k : ks) {
    for (size_t q = 0; q < queries.size(); ++q) {
      tree.Knn(queries[q], k, nn);
      ASSERT_EQ(Pairs(nn), BruteForceKnn(points, queries[q], k)) << "query " << q << " k " << k;
    }
  }
}

void ExpectRadiusMatchesBruteForce(const Points& points, const Points& queries,
                                   const std::vector<float>& radii) {
  const KdTree tree(points);
  std::vector<Neighbor> nn;
  for (float r : radii) {
    for (size_t q = 0; q < queries.size(); ++q) {
      tree.Radius(queries[q], r, nn);
      ASSERT_EQ(Pairs(nn), BruteForceRadius(points, queries[q], r)) << "query " << q << " r " << r;
    }
  }
}

TEST(KdTreeTest, SizeAndPoints) {
  const Points points = RandomCloud(100, 1);
  const KdTree tree(points);
  EXPECT_EQ(tree.size(), 100u);
  EXPECT_EQ(tree.points().data(), points.data());
}

TEST(KdTreeTest, KnnMatchesBruteForceOnARandomCloudWithDuplicates) {
  const Points points = RandomCloud(3000, 2);
  ExpectKnnMatchesBruteForce(points, Queries(points, 200, 3), {1, 2, 8, 33});
}

TEST(KdTreeTest, KnnMatchesBruteForceWithTiesOnAGrid) {
  const Points grid = ShuffledGrid(8, 4);
  Points queries = Queries(grid, 100, 5);
  // Cell centres: 8 lattice points tie at the first place, then 24, …
  for (int i = 0; i < 20; ++i) queries.push_back(grid[i] + Eigen::Vector3f(0.5f, 0.5f, 0.5f));
  ExpectKnnMatchesBruteForce(grid, queries, {1, 3, 7, 10, 27});
}

TEST(KdTreeTest, KnnMatchesBruteForceOnASampledSphere) {
  Points points = testing::SampleSphere({1, 2, 3}, 2.0, 2000, /*seed=*/6).cloud.positions;
  AddDuplicates(points, 200, 7);
  ExpectKnnMatchesBruteForce(points, Queries(points, 100, 8), {1, 16});
}

TEST(KdTreeTest, KnnOfAPointStartsWithItsLowestIndexedCopy) {
  const Points points = {{0, 0, 0}, {5, 5, 5}, {1, 0, 0}, {5, 5, 5}, {5, 5, 5}, {2, 0, 0}};
  const KdTree tree(points);
  std::vector<Neighbor> nn;
  tree.Knn({5, 5, 5}, 2, nn);
  EXPECT_THAT(Pairs(nn), ElementsAre(IndexDistance{1, 0.0f}, IndexDistance{3, 0.0f}));
  tree.Knn({1, 0, 0}, 3, nn);
  // (0, 0, 0) and (2, 0, 0) tie at distance 1: both come, by index.
  EXPECT_THAT(Pairs(nn),
              ElementsAre(IndexDistance{2, 0.0f}, IndexDistance{0, 1.0f}, IndexDistance{5, 1.0f}));
  tree.Knn({1, 0, 0}, 2, nn);
  EXPECT_THAT(Pairs(nn), ElementsAre(IndexDistance{2, 0.0f}, IndexDistance{0, 1.0f}));
}

TEST(KdTreeTest, KnnWithKBeyondSizeReturnsEveryPoint) {
  const Points points = {{0, 0, 0}, {3, 0, 0}, {1, 0, 0}, {0, 2, 0}, {1, 0, 0}};
  const KdTree tree(points);
  std::vector<Neighbor> nn;
  tree.Knn({0, 0, 0}, 8, nn);
  EXPECT_THAT(Pairs(nn),
              ElementsAre(IndexDistance{0, 0.0f}, IndexDistance{2, 1.0f}, IndexDistance{4, 1.0f},
                          IndexDistance{3, 4.0f}, IndexDistance{1, 9.0f}));
}

TEST(KdTreeTest, KnnOverwritesItsOutput) {
  const Points points = RandomCloud(50, 9);
  const KdTree tree(points);
  std::vector<Neighbor> nn(100, Neighbor{7, 7.0f});
  tree.Knn(points[0], 4, nn);
  EXPECT_EQ(Pairs(nn), BruteForceKnn(points, points[0], 4));
  tree.Knn(points[0], 0, nn);
  EXPECT_THAT(nn, IsEmpty());
}

TEST(KdTreeTest, EmptyTreeReturnsNothing) {
  const Points none;
  const KdTree tree(none);
  EXPECT_EQ(tree.size(), 0u);
  std::vector<Neighbor> nn(3, Neighbor{1, 1.0f});
  tree.Knn({0, 0, 0}, 5, nn);
  EXPECT_THAT(nn, IsEmpty());
  nn.assign(3, Neighbor{1, 1.0f});
  tree.Radius({0, 0, 0}, 10.0f, nn);
  EXPECT_THAT(nn, IsEmpty());
  RunContext context({.threads = 2});
  const Points queries = {{0, 0, 0}, {1, 1, 1}};
  absl::StatusOr<KnnTable> table = tree.BatchKnn(queries, 3, context);
  ASSERT_TRUE(table.ok()) << table.status();
  EXPECT_EQ(table->k, 3u);
  EXPECT_THAT(table->indices,
              ElementsAre(kNoIndex, kNoIndex, kNoIndex, kNoIndex, kNoIndex, kNoIndex));
  EXPECT_THAT(table->squared_distances, Each(kInf));
}

TEST(KdTreeTest, RadiusMatchesBruteForceOnARandomCloudWithDuplicates) {
  const Points points = RandomCloud(3000, 10);
  ExpectRadiusMatchesBruteForce(points, Queries(points, 200, 11), {0.0f, 0.02f, 0.1f});
}

TEST(KdTreeTest, RadiusIncludesPointsExactlyAtTheRadius) {
  const Points grid = ShuffledGrid(6, 12);
  Points queries = Queries(grid, 60, 13);
  for (int i = 0; i < 20; ++i) queries.push_back(grid[i] + Eigen::Vector3f(0.5f, 0.5f, 0.5f));
  ExpectRadiusMatchesBruteForce(grid, queries, {0.0f, 1.0f, 2.0f, std::sqrt(3.0f) / 2.0f});
  // A lattice point in the interior has 6 neighbours at distance exactly 1.
  const KdTree tree(grid);
  const auto centre = std::find(grid.begin(), grid.end(), Eigen::Vector3f(2, 2, 2)) - grid.begin();
  std::vector<Neighbor> nn;
  tree.Radius({2, 2, 2}, 1.0f, nn);
  ASSERT_EQ(nn.size(), 7u);
  EXPECT_EQ(nn[0].index, static_cast<uint32_t>(centre));
  for (size_t i = 1; i < nn.size(); ++i) EXPECT_EQ(nn[i].squared_distance, 1.0f);
}

TEST(KdTreeTest, RadiusZeroReturnsExactDuplicatesOnly) {
  const Points points = {{0, 0, 0}, {1, 1, 1},    {1, 1, 1.0000001f},
                         {1, 1, 1}, {0.5f, 0, 0}, {1, 1, 1}};
  const KdTree tree(points);
  std::vector<Neighbor> nn;
  tree.Radius({1, 1, 1}, 0.0f, nn);
  EXPECT_THAT(Pairs(nn),
              ElementsAre(IndexDistance{1, 0.0f}, IndexDistance{3, 0.0f}, IndexDistance{5, 0.0f}));
  tree.Radius({0, 0, 0}, 0.0f, nn);
  EXPECT_THAT(Pairs(nn), ElementsAre(IndexDistance{0, 0.0f}));
  tree.Radius({0.25f, 0, 0}, 0.0f, nn);
  EXPECT_THAT(nn, IsEmpty());
}

TEST(KdTreeTest, BatchKnnEqualsPerQueryKnnForAnyThreadCount) {
  const Points points = RandomCloud(4000, 14);
  const Points queries = Queries(points, 5000, 15);  // several chunks
  const KdTree tree(points);
  constexpr size_t kK = 9;
  RunContext one({.threads = 1});
  RunContext two({.threads = 2});
  absl::StatusOr<KnnTable> a = tree.BatchKnn(queries, kK, one);
  absl::StatusOr<KnnTable> b = tree.BatchKnn(queries, kK, two);
  ASSERT_TRUE(a.ok()) << a.status();
  ASSERT_TRUE(b.ok()) << b.status();
  EXPECT_EQ(a->k, kK);
  ASSERT_EQ(a->indices.size(), queries.size() * kK);
  ASSERT_EQ(a->squared_distances.size(), queries.size() * kK);
  EXPECT_EQ(a->indices, b->indices);
  EXPECT_EQ(a->squared_distances, b->squared_distances);
  std::vector<Neighbor> nn;
  for (size_t q = 0; q < queries.size(); ++q) {
    tree.Knn(queries[q], kK, nn);
    ASSERT_EQ(nn.size(), kK);
    const std::span<const uint32_t> row = a->Row(q);
    ASSERT_EQ(row.size(), kK);
    for (size_t j = 0; j < kK; ++j) {
      ASSERT_EQ(row[j], nn[j].index) << q;
      ASSERT_EQ(a->squared_distances[q * kK + j], nn[j].squared_distance) << q;
    }
  }
}

TEST(KdTreeTest, BatchKnnPadsRowsWhenKExceedsSize) {
  const Points points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
  const Points queries = Queries(points, 3000, 16);
  const KdTree tree(points);
  constexpr size_t kK = 8;
  RunContext context({.threads = 2});
  absl::StatusOr<KnnTable> table = tree.BatchKnn(queries, kK, context);
  ASSERT_TRUE(table.ok()) << table.status();
  std::vector<Neighbor> nn;
  for (size_t q = 0; q < queries.size(); ++q) {
    tree.Knn(queries[q], kK, nn);
    ASSERT_EQ(nn.size(), points.size());
    const std::span<const uint32_t> row = table->Row(q);
    for (size_t j = 0; j < kK; ++j) {
      const float distance = table->squared_distances[q * kK + j];
      if (j < points.size()) {
        ASSERT_EQ(row[j], nn[j].index) << q;
        ASSERT_EQ(distance, nn[j].squared_distance) << q;
      } else {
        ASSERT_EQ(row[j], kNoIndex) << q;
        ASSERT_EQ(distance, kInf) << q;
      }
    }
  }
}

TEST(KdTreeTest, BatchKnnReturnsCancelledWhenCancelledBeforehand) {
  const Points points = RandomCloud(500, 17);
  const KdTree tree(points);
  RunContext context({.threads = 2});
  context.Cancel();
  absl::StatusOr<KnnTable> table = tree.BatchKnn(points, 4, context);
  EXPECT_EQ(table.status().code(), absl::StatusCode::kCancelled);
}

TEST(KdTreeTest, BatchKnnWithoutQueries) {
  const Points points = RandomCloud(10, 18);
  const KdTree tree(points);
  RunContext context;
  absl::StatusOr<KnnTable> table = tree.BatchKnn({}, 4, context);
  ASSERT_TRUE(table.ok()) << table.status();
  EXPECT_EQ(table->k, 4u);
  EXPECT_THAT(table->indices, IsEmpty());
  EXPECT_THAT(table->squared_distances, IsEmpty());
}

}  // namespace
}  // namespace primesh::cloud
