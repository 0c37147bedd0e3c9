// Internal to estimate: making the normals' signs consistent.
#ifndef PRIMESH_ESTIMATE_ORIENTATION_H_
#define PRIMESH_ESTIMATE_ORIENTATION_H_

#include <cstdint>
#include <span>
#include <vector>

#include "Eigen/Core"

namespace primesh::estimate::internal {

// Flips every normal whose point sees `viewpoint` from behind: afterwards
// (viewpoint − p) · n ≥ 0 for every point.
void OrientTowards(std::span<const Eigen::Vector3f> points, const Eigen::Vector3d& viewpoint,
                   std::span<Eigen::Vector3f> normals);

// Orients the normals of the points with skip[i] == 0 consistently over the undirected graph whose
// edges are i – graph[i·degree + j] (UINT32_MAX entries ignored): a maximum spanning tree of
// |n_i · n_j| (weights quantised to 1/64) grown from one seed per connected part (Hoppe et al.
// 1992), the seed being the
// part's highest point (largest z, then lowest index) with its normal turned away from the part's
// centroid. Sequential and deterministic. Returns the number of parts.
size_t OrientByPropagation(std::span<const Eigen::Vector3f> points, std::span<const uint32_t> graph,
                           size_t degree, std::span<const uint8_t> skip,
                           std::span<Eigen::Vector3f> normals);

}  // namespace primesh::estimate::internal

#endif  // PRIMESH_ESTIMATE_ORIENTATION_H_
