#include "local_fit.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "Eigen/Cholesky"
#include "Eigen/Eigenvalues"

namespace primesh::estimate::internal {

PcaFit WeightedPca(std::span<const Eigen::Vector3f> points, const Eigen::Vector3f& center,
                   std::span<const cloud::Neighbor> neighbors, double r) {
  PcaFit fit;
  fit.count = static_cast<int>(neighbors.size());
  if (neighbors.size() < 3) return fit;
  const Eigen::Vector3d c = center.cast<double>();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const cloud::Neighbor& n : neighbors) mean += points[n.index].cast<double>() - c;
  mean /= static_cast<double>(neighbors.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  double weight_sum = 0.0;
  for (const cloud::Neighbor& n : neighbors) {
    // Scaled by 1/r, so that the eigen solver sees values near 1 at every scale and the weight
    // exp(−‖d_j − μ‖² / r²) is exp(−‖d‖²).
    const Eigen::Vector3d d = (points[n.index].cast<double>() - c - mean) / r;
    const double w = std::exp(static_cast<float>(-d.squaredNorm()));  // float exp: 2x faster
    cov.noalias() += w * d * d.transpose();
    weight_sum += w;
  }
  cov /= weight_sum;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  const Eigen::Vector3d& values = solver.eigenvalues();  // ascending
  const double scale = r * r;
  fit.lambda2 = std::max(0.0, values[0]) * scale;
  fit.lambda1 = std::max(0.0, values[1]) * scale;
  fit.lambda0 = std::max(0.0, values[2]) * scale;
  fit.e2 = solver.eigenvectors().col(0);
  fit.e1 = solver.eigenvectors().col(1);
  fit.e0 = solver.eigenvectors().col(2);
  return fit;
}

bool IsSurfaceLike(const PcaFit& fit, const SurfaceTest& test) {
  return fit.count >= std::max(3, test.min_count) &&
         fit.lambda1 >= test.min_planarity * fit.lambda0 && fit.lambda1 > 0.0 &&
         fit.lambda2 < test.max_ratio * fit.lambda0 && fit.lambda2 < test.max_ratio * fit.lambda1;
}

HeightFieldFit FitHeightField(std::span<const Eigen::Vector3f> points,
                              const Eigen::Vector3f& center,
                              std::span<const cloud::Neighbor> neighbors, const PcaFit& frame,
                              double r) {
  const int n = static_cast<int>(neighbors.size());
  const bool quadratic = n >= 10;
  const int params = quadratic ? 6 : 3;
  const HeightFieldFit pca{.sigma = std::sqrt(std::max(0.0, frame.lambda2))};
  if (n <= params) return pca;
  // The neighbours in the frame, (u, v, height), scaled by 1/r; computed once for both passes.
  thread_local std::vector<Eigen::Vector3d> local;
  local.resize(n);
  const Eigen::Vector3d c = center.cast<double>();
  const double inv_r = 1.0 / r;
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector3d d = (points[neighbors[j].index].cast<double>() - c) * inv_r;
    local[j] = {d.dot(frame.e0), d.dot(frame.e1), d.dot(frame.e2)};
  }
  // The normal equations from moment sums: Σ uᵃvᵇ up to degree 4 and Σ uᵃvᵇh up to degree 2,
  // far cheaper than 36 products per point.
  double m[15] = {}, mh[6] = {};
  for (const Eigen::Vector3d& q : local) {
    const double u = q.x(), v = q.y(), h = q.z(), uu = u * u, uv = u * v, vv = v * v;
    m[0] += 1, m[1] += u, m[2] += v, m[3] += uu, m[4] += uv, m[5] += vv;
    m[6] += uu * u, m[7] += uu * v, m[8] += u * vv, m[9] += vv * v;
    m[10] += uu * uu, m[11] += uu * uv, m[12] += uu * vv, m[13] += uv * vv, m[14] += vv * vv;
    mh[0] += h, mh[1] += u * h, mh[2] += v * h, mh[3] += uu * h, mh[4] += uv * h, mh[5] += vv * h;
  }
  Eigen::Matrix<double, 6, 6> ata;
  ata << m[0], m[1], m[2], m[3], m[4], m[5],  //
      m[1], m[3], m[4], m[6], m[7], m[8],     //
      m[2], m[4], m[5], m[7], m[8], m[9],     //
      m[3], m[6], m[7], m[10], m[11], m[12],  //
      m[4], m[7], m[8], m[11], m[12], m[13],  //
      m[5], m[8], m[9], m[12], m[13], m[14];
  Eigen::Matrix<double, 6, 1> atb = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(mh);
  if (!quadratic) {  // a plane: the quadratic unknowns pinned to 0
    ata.bottomRows<3>().setZero();
    ata.rightCols<3>().setZero();
    ata.bottomRightCorner<3, 3>().setIdentity();
    atb.tail<3>().setZero();
  }
  const Eigen::Matrix<double, 6, 1> coef = ata.ldlt().solve(atb);
  if (!coef.allFinite()) return pca;
  double sum = 0.0;
  for (const Eigen::Vector3d& q : local) {
    const double u = q.x(), v = q.y();
    const double residual = q.z() - (coef[0] + coef[1] * u + coef[2] * v + coef[3] * u * u +
                                     coef[4] * u * v + coef[5] * v * v);
    const double du = coef[1] + 2.0 * coef[3] * u + coef[4] * v;
    const double dv = coef[2] + coef[4] * u + 2.0 * coef[5] * v;
    sum += residual * residual / (1.0 + du * du + dv * dv);
  }
  return {.sigma = r * std::sqrt(sum / (n - params)),
          .center_distance =
              r * std::abs(coef[0]) / std::sqrt(1.0 + coef[1] * coef[1] + coef[2] * coef[2])};
}

}  // namespace primesh::estimate::internal
