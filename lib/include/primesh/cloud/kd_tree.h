// Neighbourhood queries over a point set: a k-d tree (nanoflann) answering k-nearest-neighbour
// and radius queries, one at a time or as a parallel batch.
//
//   KdTree tree(cloud.positions);                 // the positions must outlive the tree
//   std::vector<Neighbor> nn;
//   tree.Knn(cloud.positions[0], 8, nn);          // sorted by distance, the point itself first
//   tree.Radius(cloud.positions[0], 0.05f, nn);   // every point within 0.05, sorted
//   PRIMESH_ASSIGN_OR_RETURN(KnnTable table, tree.BatchKnn(cloud.positions, 8, context));
#ifndef PRIMESH_CLOUD_KD_TREE_H_
#define PRIMESH_CLOUD_KD_TREE_H_

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "Eigen/Core"
#include "absl/status/statusor.h"
#include "primesh/core/run_context.h"

namespace primesh::cloud {

struct Neighbor {
  uint32_t index;
  float squared_distance;
};

// k nearest neighbours of many queries in one flat table: row q is
// indices[q·k, (q+1)·k), sorted by distance. A row of a tree with fewer than k points is padded
// with the index UINT32_MAX and distance +inf.
struct KnnTable {
  size_t k = 0;
  std::vector<uint32_t> indices;
  std::vector<float> squared_distances;

  std::span<const uint32_t> Row(size_t q) const { return {indices.data() + q * k, k}; }
};

// Whether a radius query sorts its results; sorting thousands of neighbours costs more than the
// search when the caller only sums over them.
enum class NeighborOrder { kSorted, kAny };

class KdTree {
 public:
  // Builds the tree over `points`, which must stay alive and unchanged while the tree is used.
  explicit KdTree(std::span<const Eigen::Vector3f> points);
  ~KdTree();
  KdTree(const KdTree&) = delete;
  KdTree& operator=(const KdTree&) = delete;

  size_t size() const { return points_.size(); }
  std::span<const Eigen::Vector3f> points() const { return points_; }

  // The min(k, size()) points closest to `query`, sorted by (distance, index): a tie at the k-th
  // place keeps the smaller indices, as a brute-force search would. `out` is overwritten.
  void Knn(const Eigen::Vector3f& query, size_t k, std::vector<Neighbor>& out) const;

  // Every point with distance ≤ radius from `query` (radius 0: its exact duplicates), sorted by
  // (distance, index); `out` is overwritten.
  void Radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out,
              NeighborOrder order = NeighborOrder::kSorted) const;

  // Radius in no particular order, but gives up once more than `limit` points are found: returns
  // false then, `out` holding an arbitrary subset. Bounds the cost of a query whose radius may
  // take in most of the cloud.
  bool RadiusAtMost(const Eigen::Vector3f& query, float radius, size_t limit,
                    std::vector<Neighbor>& out) const;

  // Knn for every query, in parallel on the context; kCancelled / kDeadlineExceeded if stopped.
  absl::StatusOr<KnnTable> BatchKnn(std::span<const Eigen::Vector3f> queries, size_t k,
                                    RunContext& context) const;

 private:
  struct Index;
  std::span<const Eigen::Vector3f> points_;
  std::unique_ptr<Index> index_;
};

}  // namespace primesh::cloud

#endif  // PRIMESH_CLOUD_KD_TREE_H_
