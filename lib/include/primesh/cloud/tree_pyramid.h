// Radius queries whose cost stays bounded however dense the cloud is
// relative to the neighbourhood it needs. A k-d tree over every point and over nested, spatially
// even subsets of a quarter, a sixteenth, … of them (every 4^j-th point in Morton order): a query
// that would return more than a bound on one level is answered on the next, coarser one. On a
// surface a level holds a quarter of the points of the one below, so doubling a radius costs one
// level, and the sums of §2.1 (weighted covariance, height-field residuals, smoothing weights)
// over an even subset estimate those over all points without bias; so do detection's neighbour
// votes (detect/coherent_labels.h).
//
// This is what lets a densely sampled, very noisy surface (the paper's 2 % of the diagonal on a
// 200k-point part: σ about eight point spacings) reach the neighbourhood size at which it looks
// like a surface, without searches through tens of thousands of points per point.
#ifndef PRIMESH_CLOUD_TREE_PYRAMID_H_
#define PRIMESH_CLOUD_TREE_PYRAMID_H_

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "Eigen/Core"
#include "primesh/cloud/kd_tree.h"

namespace primesh::cloud {

class TreePyramid {
 public:
  // `points` in a spatially coherent (Morton) order; `full` indexes all of them. Both must
  // outlive the pyramid. Levels are added while a level keeps at least `min_level_points`.
  TreePyramid(std::span<const Eigen::Vector3f> points, const KdTree& full,
              size_t min_level_points = 4096);
  ~TreePyramid();
  TreePyramid(const TreePyramid&) = delete;
  TreePyramid& operator=(const TreePyramid&) = delete;

  // Level 0 is every point; level j holds every 4^j-th.
  int levels() const { return static_cast<int>(subsets_.size()) + 1; }

  // The level-`level` points within `radius` of `query`, as indices into all points, in no
  // particular order; false (with `out` holding an arbitrary subset) when there are more than
  // `limit`.
  bool RadiusAtMost(int level, const Eigen::Vector3f& query, float radius, size_t limit,
                    std::vector<Neighbor>& out) const;

  // RadiusAtMost on the finest level from `from_level` on that holds at most `limit` points
  // within `radius`: returns that level, or −1 when even the coarsest holds more.
  int RadiusOnFinestLevel(int from_level, const Eigen::Vector3f& query, float radius, size_t limit,
                          std::vector<Neighbor>& out) const;

 private:
  struct Subset {
    std::vector<Eigen::Vector3f> points;
    std::vector<uint32_t> full_index;
    std::unique_ptr<KdTree> tree;
  };
  const KdTree& full_;
  std::vector<Subset> subsets_;  // level j + 1
};

}  // namespace primesh::cloud

#endif  // PRIMESH_CLOUD_TREE_PYRAMID_H_
