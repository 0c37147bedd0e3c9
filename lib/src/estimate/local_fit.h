// Internal to estimate: the two local fits of §2.1 — the weighted PCA of one level and the
// second-order height field that measures the noise.
#ifndef PRIMESH_ESTIMATE_LOCAL_FIT_H_
#define PRIMESH_ESTIMATE_LOCAL_FIT_H_

#include <span>

#include "Eigen/Core"
#include "primesh/cloud/kd_tree.h"

namespace primesh::estimate::internal {

// The weighted PCA of one neighbourhood: eigenvalues λ0 ≥ λ1 ≥ λ2 and their eigenvectors; e2 is
// the normal.
struct PcaFit {
  double lambda0 = 0, lambda1 = 0, lambda2 = 0;
  Eigen::Vector3d e0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d e1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d e2 = Eigen::Vector3d::Zero();
  int count = 0;
};

// The covariance C = Σ ω_j (d_j − μ)(d_j − μ)ᵀ / Σ ω_j with ω_j = exp(−‖d_j − μ‖² / r²) over the
// neighbours of `center` in `neighbors` (coordinates are taken relative to `center`, which keeps
// the sums exact far from the origin), μ their centre of mass.
PcaFit WeightedPca(std::span<const Eigen::Vector3f> points, const Eigen::Vector3f& center,
                   std::span<const cloud::Neighbor> neighbors, double r);

// When a neighbourhood counts as a surface (EstimateOptions documents each bound).
struct SurfaceTest {
  double max_ratio;      // λ2/λ0 and λ2/λ1 below this
  double min_planarity;  // λ1/λ0 at least this
  int min_count;         // at least this many points
};

// True when `fit` is a surface rather than a line or a blob.
bool IsSurfaceLike(const PcaFit& fit, const SurfaceTest& test);

// The least-squares height field h(u, v) = a + b·u + c·v + d·u² + e·u·v + f·v² over the frame
// (e0, e1, e2) at `center`: the RMS distance of the neighbours from it (σ), and the distance of
// `center` itself, distances being height residuals over √(1 + |∇h|²). σ divides by n − 6 (n − 3
// for the plane used when fewer than 10 points are given) rather than the paper's n, so that it is
// not biased low in the small neighbourhoods of sparse points. `r` scales the coordinates for
// conditioning.
struct HeightFieldFit {
  double sigma = 0.0;
  double center_distance = 0.0;
};
HeightFieldFit FitHeightField(std::span<const Eigen::Vector3f> points,
                              const Eigen::Vector3f& center,
                              std::span<const cloud::Neighbor> neighbors, const PcaFit& frame,
                              double r);

}  // namespace primesh::estimate::internal

#endif  // PRIMESH_ESTIMATE_LOCAL_FIT_H_
