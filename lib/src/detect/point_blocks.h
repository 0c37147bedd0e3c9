// Internal to lib/src/detect: the working set cut into runs of consecutive points — spatially
// compact, since the set is in Morton order — each with a bounding ball and its points' largest
// tolerance, so that a pass of every point against one shape skips the runs the shape cannot
// reach. A point's distance to a surface differs from the ball centre's by at most the ball's
// radius (the distance to a set is 1-Lipschitz), so when the centre lies further than the radius
// plus the largest tolerance no point of the run is within its own tolerance. The passes that
// extract a shape look at every point for each candidate tried; on `office1` they were a fifth of
// detection, most of it on points metres away from the shape.
//
//   const PointBlocks blocks(ws);
//   for (size_t b = 0; b < blocks.size(); ++b) {
//     if (!blocks.MayReach(probe, b)) continue;
//     for (uint32_t i = blocks.begin(b); i < blocks.end(b); ++i) Test(i);
//   }
#ifndef PRIMESH_SRC_DETECT_POINT_BLOCKS_H_
#define PRIMESH_SRC_DETECT_POINT_BLOCKS_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "working_set.h"

namespace primesh::detect::internal {

class PointBlocks {
 public:
  // Points per run: small enough to be compact on a sparse scan, large enough that the test is
  // rare next to the points it spares.
  static constexpr uint32_t kRun = 128;

  explicit PointBlocks(const WorkingSet& ws) : count_(static_cast<uint32_t>(ws.size())) {
    for (uint32_t begin = 0; begin < count_; begin += kRun) {
      const uint32_t end = std::min(count_, begin + kRun);
      Eigen::AlignedBox3d box;
      float tolerance = 0.0f;
      for (uint32_t i = begin; i < end; ++i) {
        box.extend(ws.position[i]);
        tolerance = std::max(tolerance, ws.tolerance[i]);
      }
      const Eigen::Vector3d center = box.center();
      double radius = 0.0;
      for (uint32_t i = begin; i < end; ++i) {
        radius = std::max(radius, (ws.position[i] - center).norm());
      }
      // The distances are computed in double from coordinates of any size: a margin far above
      // their rounding keeps every point that is within its tolerance.
      const double reach = radius + tolerance;
      blocks_.push_back({center, reach * (1.0 + 1e-6) + 1e-12 * center.norm()});
    }
  }

  size_t size() const { return blocks_.size(); }
  uint32_t begin(size_t b) const { return static_cast<uint32_t>(b) * kRun; }
  uint32_t end(size_t b) const { return std::min(count_, begin(b) + kRun); }

  // False when no point of run b can be within its tolerance of the probed shape.
  template <class P>
  bool MayReach(const P& probe, size_t b) const {
    return !probe.DistanceIsExact() ||
           std::abs(probe.SignedDistance(blocks_[b].center)) <= blocks_[b].reach;
  }

 private:
  struct Block {
    Eigen::Vector3d center;
    double reach;  // the ball's radius plus the largest tolerance, with a rounding margin
  };
  uint32_t count_;
  std::vector<Block> blocks_;
};

}  // namespace primesh::detect::internal

#endif  // PRIMESH_SRC_DETECT_POINT_BLOCKS_H_
