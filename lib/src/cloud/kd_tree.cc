#include "primesh/cloud/kd_tree.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nanoflann.hpp"
#include "primesh/core/parallel.h"

namespace primesh::cloud {
namespace {

struct Adaptor {
  std::span<const Eigen::Vector3f> points;
  size_t kdtree_get_point_count() const { return points.size(); }
  float kdtree_get_pt(uint32_t i, size_t dim) const { return points[i][dim]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>,
                                                 Adaptor, 3, uint32_t>;

// Ordering by (distance, index) makes ties independent of the tree's traversal.
bool Closer(const Neighbor& a, const Neighbor& b) {
  return a.squared_distance < b.squared_distance ||
         (a.squared_distance == b.squared_distance && a.index < b.index);
}

void SortNeighbors(std::vector<Neighbor>& out) { std::sort(out.begin(), out.end(), Closer); }

// nanoflann offers a leaf point to a result set only when its distance is strictly below
// worstDist(), so the collectors below report the next float above their bound: a point exactly
// at the bound (a duplicate for radius 0, a tie with the k-th neighbour) still reaches addPoint.

// Keeps the k smallest (distance, index) pairs, sorted: the same set and order as a brute-force
// search, whatever the traversal order (nanoflann's own set keeps whichever tie it met first).
class KnnCollector {
 public:
  KnnCollector(size_t k, std::vector<Neighbor>& out) : k_(k), out_(out) { out_.clear(); }
  size_t size() const { return out_.size(); }
  bool full() const { return out_.size() == k_; }
  bool addPoint(float dist, uint32_t index) {
    const Neighbor n{index, dist};
    if (full()) {
      if (!Closer(n, out_.back())) return true;
      out_.pop_back();
    }
    out_.insert(std::upper_bound(out_.begin(), out_.end(), n, Closer), n);
    if (full()) worst_ = std::nextafter(out_.back().squared_distance, kInf);
    return true;
  }
  // Called at every node the search visits, so it is kept rather than computed.
  float worstDist() const { return worst_; }

 private:
  static constexpr float kInf = std::numeric_limits<float>::infinity();
  size_t k_;
  std::vector<Neighbor>& out_;
  float worst_ = kInf;
};

// Collects radius results straight into Neighbor records, avoiding nanoflann's pair vector.
class RadiusCollector {
 public:
  RadiusCollector(float radius_sq, std::vector<Neighbor>& out,
                  size_t limit = std::numeric_limits<size_t>::max())
      : radius_sq_(radius_sq),
        worst_(std::nextafter(radius_sq, std::numeric_limits<float>::infinity())),
        limit_(limit),
        out_(out) {}
  void init() { out_.clear(); }
  void clear() { out_.clear(); }
  size_t size() const { return out_.size(); }
  bool full() const { return true; }
  bool addPoint(float dist, uint32_t index) {
    if (dist <= radius_sq_) out_.push_back({index, dist});
    return out_.size() <= limit_;  // false ends the search
  }
  float worstDist() const { return worst_; }

 private:
  float radius_sq_;
  float worst_;
  size_t limit_;
  std::vector<Neighbor>& out_;
};

}  // namespace

struct KdTree::Index {
  explicit Index(std::span<const Eigen::Vector3f> points)
      : adaptor{points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
  Adaptor adaptor;
  Tree tree;
};

KdTree::KdTree(std::span<const Eigen::Vector3f> points)
    : points_(points), index_(std::make_unique<Index>(points)) {}

KdTree::~KdTree() = default;

void KdTree::Knn(const Eigen::Vector3f& query, size_t k, std::vector<Neighbor>& out) const {
  k = std::min(k, points_.size());
  KnnCollector collector(k, out);
  if (k == 0) return;
  out.reserve(k);
  index_->tree.findNeighbors(collector, query.data(), nanoflann::SearchParams());
}

void KdTree::Radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out,
                    NeighborOrder order) const {
  RadiusCollector collector(radius * radius, out);
  out.clear();
  index_->tree.findNeighbors(collector, query.data(), nanoflann::SearchParams());
  if (order == NeighborOrder::kSorted) SortNeighbors(out);
}

bool KdTree::RadiusAtMost(const Eigen::Vector3f& query, float radius, size_t limit,
                          std::vector<Neighbor>& out) const {
  RadiusCollector collector(radius * radius, out, limit);
  out.clear();
  index_->tree.findNeighbors(collector, query.data(), nanoflann::SearchParams());
  return out.size() <= limit;
}

absl::StatusOr<KnnTable> KdTree::BatchKnn(std::span<const Eigen::Vector3f> queries, size_t k,
                                          RunContext& context) const {
  KnnTable table;
  table.k = k;
  table.indices.assign(queries.size() * k, std::numeric_limits<uint32_t>::max());
  table.squared_distances.assign(queries.size() * k, std::numeric_limits<float>::infinity());
  absl::Status status =
      ParallelFor(context, queries.size(), 2048, [&](size_t begin, size_t end, size_t) {
        std::vector<Neighbor> nn;
        for (size_t q = begin; q < end; ++q) {
          Knn(queries[q], k, nn);
          for (size_t j = 0; j < nn.size(); ++j) {
            table.indices[q * k + j] = nn[j].index;
            table.squared_distances[q * k + j] = nn[j].squared_distance;
          }
        }
      });
  if (!status.ok()) return status;
  return table;
}

}  // namespace primesh::cloud
