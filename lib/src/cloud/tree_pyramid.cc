#include "primesh/cloud/tree_pyramid.h"

namespace primesh::cloud {

TreePyramid::TreePyramid(std::span<const Eigen::Vector3f> points, const KdTree& full,
                         size_t min_level_points)
    : full_(full) {
  size_t count = 0;
  for (size_t stride = 4; points.size() / stride >= min_level_points; stride *= 4) ++count;
  subsets_.reserve(count);  // the trees keep spans of their subset's points
  for (size_t stride = 4; points.size() / stride >= min_level_points; stride *= 4) {
    Subset& s = subsets_.emplace_back();
    for (size_t i = 0; i < points.size(); i += stride) {
      s.points.push_back(points[i]);
      s.full_index.push_back(static_cast<uint32_t>(i));
    }
    s.tree = std::make_unique<KdTree>(s.points);
  }
}

TreePyramid::~TreePyramid() = default;

bool TreePyramid::RadiusAtMost(int level, const Eigen::Vector3f& query, float radius, size_t limit,
                               std::vector<Neighbor>& out) const {
  if (level == 0) return full_.RadiusAtMost(query, radius, limit, out);
  const Subset& s = subsets_[static_cast<size_t>(level - 1)];
  const bool complete = s.tree->RadiusAtMost(query, radius, limit, out);
  for (Neighbor& n : out) n.index = s.full_index[n.index];
  return complete;
}

int TreePyramid::RadiusOnFinestLevel(int from_level, const Eigen::Vector3f& query, float radius,
                                     size_t limit, std::vector<Neighbor>& out) const {
  for (int level = from_level; level < levels(); ++level) {
    if (RadiusAtMost(level, query, radius, limit, out)) return level;
  }
  return -1;
}

}  // namespace primesh::cloud
