#include "primesh/cloud/spatial_order.h"

#include <algorithm>

#include "Eigen/Geometry"
#include "oneapi/tbb/parallel_sort.h"

namespace primesh::cloud {
namespace {

// Spreads the low 21 bits of v so that two zero bits separate each.
uint64_t Spread(uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

}  // namespace

std::vector<uint64_t> MortonCodes(std::span<const Eigen::Vector3f> points) {
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3f& p : points) box.extend(p.cast<double>());
  const double extent = points.empty() ? 1.0 : std::max(box.sizes().maxCoeff(), 1e-30);
  const double scale = static_cast<double>((1u << 21) - 1) / extent;
  std::vector<uint64_t> codes(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d q = (points[i].cast<double>() - box.min()) * scale;
    codes[i] = Spread(static_cast<uint64_t>(q.x())) | Spread(static_cast<uint64_t>(q.y())) << 1 |
               Spread(static_cast<uint64_t>(q.z())) << 2;
  }
  return codes;
}

std::vector<uint32_t> MortonOrder(std::span<const Eigen::Vector3f> points) {
  const std::vector<uint64_t> codes = MortonCodes(points);
  std::vector<std::pair<uint64_t, uint32_t>> keyed(points.size());
  for (size_t i = 0; i < points.size(); ++i) keyed[i] = {codes[i], static_cast<uint32_t>(i)};
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<uint32_t> order(points.size());
  for (size_t i = 0; i < keyed.size(); ++i) order[i] = keyed[i].second;
  return order;
}

}  // namespace primesh::cloud
