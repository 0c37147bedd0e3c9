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

// nanoflann's L2_Simple_Adaptor::evalMetric for one point, operation for operation.
inline float SquaredDistance(const float* query, const Eigen::Vector3f& p) {
  float dist = 0.0f;
  const float d0 = query[0] - p[0], d1 = query[1] - p[1], d2 = query[2] - p[2];
  dist += d0 * d0;
  dist += d1 * d1;
  dist += d2 * d2;
  return dist;
}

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

  // The points of one leaf (`points[i]` is point `indices[i]`), in order, as addPoint would take
  // them, but without a branch per point: a leaf's points straddle the sphere unpredictably.
  // Checks the limit once per leaf, which changes only which arbitrary subset a failed query
  // leaves behind.
  bool AddLeaf(const float* query, const Eigen::Vector3f* points, const uint32_t* indices,
               size_t n) {
    constexpr size_t kBlock = 16;
    Neighbor block[kBlock];
    for (size_t begin = 0; begin < n; begin += kBlock) {
      const size_t end = std::min(n, begin + kBlock);
      size_t count = 0;
      for (size_t i = begin; i < end; ++i) {
        const float dist = SquaredDistance(query, points[i]);
        block[count] = {indices[i], dist};
        count += dist <= radius_sq_ ? 1 : 0;
      }
      out_.insert(out_.end(), block, block + count);
    }
    return out_.size() <= limit_;
  }

 private:
  float radius_sq_;
  float worst_;
  size_t limit_;
  std::vector<Neighbor>& out_;
};

}  // namespace

// nanoflann builds the tree; the searches below walk it themselves, exactly as
// KDTreeSingleIndexAdaptor::findNeighbors does (the same visiting order, pruning and float
// arithmetic, hence the same results in the same order), but read each leaf's points from a copy
// laid out in leaf order: nanoflann reaches them through its index permutation, one scattered
// load per point, which is most of the time of a radius query.
struct KdTree::Index {
  explicit Index(std::span<const Eigen::Vector3f> points)
      : adaptor{points}, tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    leaf_points.reserve(tree.vAcc.size());
    for (const uint32_t i : tree.vAcc) leaf_points.push_back(points[i]);
  }

  // nanoflann's findNeighbors with a one-point query.
  template <class Collector>
  void Search(Collector& collector, const Eigen::Vector3f& query) const {
    if (tree.vAcc.empty() || tree.root_node == nullptr) return;
    float dists[3] = {0.0f, 0.0f, 0.0f};
    float distsq = 0.0f;
    for (int i = 0; i < 3; ++i) {
      if (query[i] < tree.root_bbox[i].low) {
        dists[i] = (query[i] - tree.root_bbox[i].low) * (query[i] - tree.root_bbox[i].low);
        distsq += dists[i];
      }
      if (query[i] > tree.root_bbox[i].high) {
        dists[i] = (query[i] - tree.root_bbox[i].high) * (query[i] - tree.root_bbox[i].high);
        distsq += dists[i];
      }
    }
    SearchLevel(collector, query.data(), tree.root_node, distsq, dists);
  }

  // nanoflann's searchLevel (epsError 1); false once the collector wants no more points.
  template <class Collector>
  bool SearchLevel(Collector& collector, const float* vec, const Tree::Node* node, float mindistsq,
                   float* dists) const {
    if (node->child1 == nullptr && node->child2 == nullptr) {
      const size_t left = node->node_type.lr.left, right = node->node_type.lr.right;
      if constexpr (requires { collector.AddLeaf(vec, nullptr, nullptr, 0); }) {
        return collector.AddLeaf(vec, leaf_points.data() + left, tree.vAcc.data() + left,
                                 right - left);
      } else {
        const float worst = collector.worstDist();
        for (size_t i = left; i < right; ++i) {
          const float dist = SquaredDistance(vec, leaf_points[i]);
          if (dist < worst && !collector.addPoint(dist, tree.vAcc[i])) return false;
        }
        return true;
      }
    }
    const int idx = node->node_type.sub.divfeat;
    const float val = vec[idx];
    const float diff1 = val - node->node_type.sub.divlow;
    const float diff2 = val - node->node_type.sub.divhigh;
    const Tree::Node* best;
    const Tree::Node* other;
    float cut_dist;
    if (diff1 + diff2 < 0) {
      best = node->child1;
      other = node->child2;
      cut_dist = (val - node->node_type.sub.divhigh) * (val - node->node_type.sub.divhigh);
    } else {
      best = node->child2;
      other = node->child1;
      cut_dist = (val - node->node_type.sub.divlow) * (val - node->node_type.sub.divlow);
    }
    if (!SearchLevel(collector, vec, best, mindistsq, dists)) return false;
    const float dst = dists[idx];
    mindistsq = mindistsq + cut_dist - dst;
    dists[idx] = cut_dist;
    if (mindistsq <= collector.worstDist()) {
      if (!SearchLevel(collector, vec, other, mindistsq, dists)) return false;
    }
    dists[idx] = dst;
    return true;
  }

  Adaptor adaptor;
  Tree tree;
  std::vector<Eigen::Vector3f> leaf_points;  // points[tree.vAcc[i]]
};

KdTree::KdTree(std::span<const Eigen::Vector3f> points)
    : points_(points), index_(std::make_unique<Index>(points)) {}

KdTree::~KdTree() = default;

void KdTree::Knn(const Eigen::Vector3f& query, size_t k, std::vector<Neighbor>& out) const {
  k = std::min(k, points_.size());
  KnnCollector collector(k, out);
  if (k == 0) return;
  out.reserve(k);
  index_->Search(collector, query);
}

void KdTree::Radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out,
                    NeighborOrder order) const {
  RadiusCollector collector(radius * radius, out);
  out.clear();
  index_->Search(collector, query);
  if (order == NeighborOrder::kSorted) SortNeighbors(out);
}

bool KdTree::RadiusAtMost(const Eigen::Vector3f& query, float radius, size_t limit,
                          std::vector<Neighbor>& out) const {
  RadiusCollector collector(radius * radius, out, limit);
  out.clear();
  index_->Search(collector, query);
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
