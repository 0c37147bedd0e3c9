// Internal to detect: the octree of Efficient RANSAC's local sampling, implicit in points sorted
// by Morton code — the points of one cell at level l share the top 3·l code bits and so form a
// contiguous range of the sorted order.
#ifndef PRIMESH_DETECT_OCTREE_H_
#define PRIMESH_DETECT_OCTREE_H_

#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace primesh::detect::internal {

class MortonOctree {
 public:
  static constexpr int kMaxLevel = 21;

  // `sorted_codes`: the points' Morton codes (cloud::MortonCodes), ascending.
  explicit MortonOctree(std::vector<uint64_t> sorted_codes) : codes_(std::move(sorted_codes)) {}

  // The range [first, last) of sorted positions in the level-`level` cell holding position i
  // (level 0 is the root: every point).
  std::pair<uint32_t, uint32_t> Cell(uint32_t i, int level) const {
    // Codes have 63 bits, so neither shift nor (prefix + 1) << shift overflows.
    const int shift = 3 * (kMaxLevel - level);
    const uint64_t prefix = codes_[i] >> shift;
    const auto first = std::lower_bound(codes_.begin(), codes_.end(), prefix << shift);
    const auto last = std::lower_bound(first, codes_.end(), (prefix + 1) << shift);
    return {static_cast<uint32_t>(first - codes_.begin()),
            static_cast<uint32_t>(last - codes_.begin())};
  }

 private:
  std::vector<uint64_t> codes_;
};

}  // namespace primesh::detect::internal

#endif  // PRIMESH_DETECT_OCTREE_H_
