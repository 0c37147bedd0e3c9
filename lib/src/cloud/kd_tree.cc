#include "primesh/cloud/kd_tree.h"

#include <algorithm>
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

// Sorting by (distance, index) makes tie order independent of the tree's traversal.
void SortNeighbors(std::vector<Neighbor>& out) {
  std::sort(out.begin(), out.end(), [](const Neighbor& a, const Neighbor& b) {
    return a.squared_distance < b.squared_distance ||
           (a.squared_distance == b.squared_distance && a.index < b.index);
  });
}

// Collects radius results straight into Neighbor records, avoiding nanoflann's pair vector.
class RadiusCollector {
 public:
  RadiusCollector(float radius_sq, std::vector<Neighbor>& out) : radius_sq_(radius_sq), out_(out) {}
  void init() { out_.clear(); }
  void clear() { out_.clear(); }
  size_t size() const { return out_.size(); }
  bool full() const { return true; }
  bool addPoint(float dist, uint32_t index) {
    if (dist <= radius_sq_) out_.push_back({index, dist});
    return true;
  }
  float worstDist() const { return radius_sq_; }

 private:
  float radius_sq_;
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
  out.resize(k);
  if (k == 0) return;
  // Neighbor is {uint32, float}: fill the two halves through scratch arrays of the same length.
  thread_local std::vector<uint32_t> indices;
  thread_local std::vector<float> distances;
  indices.resize(k);
  distances.resize(k);
  const size_t found = index_->tree.knnSearch(query.data(), k, indices.data(), distances.data());
  out.resize(found);
  for (size_t i = 0; i < found; ++i) out[i] = {indices[i], distances[i]};
  SortNeighbors(out);
}

void KdTree::Radius(const Eigen::Vector3f& query, float radius, std::vector<Neighbor>& out) const {
  RadiusCollector collector(radius * radius, out);
  out.clear();
  index_->tree.findNeighbors(collector, query.data(), nanoflann::SearchParams());
  SortNeighbors(out);
}

absl::StatusOr<KnnTable> KdTree::BatchKnn(std::span<const Eigen::Vector3f> queries, size_t k,
                                          RunContext& context) const {
  KnnTable table;
  table.k = k;
  table.indices.assign(queries.size() * k, std::numeric_limits<uint32_t>::max());
  table.squared_distances.assign(queries.size() * k, std::numeric_limits<float>::infinity());
  absl::Status status = ParallelFor(context, queries.size(), 2048, [&](size_t begin, size_t end,
                                                                       size_t) {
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
