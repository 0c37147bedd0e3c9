// A spatially coherent order of points: sorted along a Morton (Z-order) curve, so that points
// close in space are mostly close in memory. Stages that visit every point's neighbourhood run
// several times faster over a cloud in this order than over one in arbitrary order.
//
//   std::vector<uint32_t> order = MortonOrder(cloud.positions);
//   for (uint32_t i : order) Visit(cloud.positions[i]);   // neighbours were visited just before
#ifndef PRIMESH_CLOUD_SPATIAL_ORDER_H_
#define PRIMESH_CLOUD_SPATIAL_ORDER_H_

#include <cstdint>
#include <span>
#include <vector>

#include "Eigen/Core"

namespace primesh::cloud {

// The indices of `points` sorted by their Morton code on a 2^21 grid over the bounding box (ties
// by index, so the order is deterministic). Points must be finite. Sorts in parallel on the
// calling thread's task arena.
std::vector<uint32_t> MortonOrder(std::span<const Eigen::Vector3f> points);

// The Morton code of every point on that grid: 21 bits per axis, interleaved x, y, z from the
// least significant bit up. Points sharing the top 3·l bits lie in one cell of an octree of depth
// l over the (cubic hull of the) bounding box.
std::vector<uint64_t> MortonCodes(std::span<const Eigen::Vector3f> points);

}  // namespace primesh::cloud

#endif  // PRIMESH_CLOUD_SPATIAL_ORDER_H_
