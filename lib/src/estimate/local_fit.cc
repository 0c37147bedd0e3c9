#include "local_fit.h"

#include <algorithm>
#include <cmath>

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
    const double w = std::exp(-d.squaredNorm());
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

double HeightFieldNoise(std::span<const Eigen::Vector3f> points, const Eigen::Vector3f& center,
                        std::span<const cloud::Neighbor> neighbors, const PcaFit& frame, double r) {
  const int n = static_cast<int>(neighbors.size());
  const bool quadratic = n >= 10;
  const int params = quadratic ? 6 : 3;
  if (n <= params) return std::sqrt(std::max(0.0, frame.lambda2));
  const Eigen::Vector3d c = center.cast<double>();
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
  auto basis = [quadratic](double u, double v) {
    Eigen::Matrix<double, 6, 1> b;
    b << 1.0, u, v, quadratic ? u * u : 0.0, quadratic ? u * v : 0.0, quadratic ? v * v : 0.0;
    return b;
  };
  const double inv_r = 1.0 / r;
  for (const cloud::Neighbor& nb : neighbors) {
    const Eigen::Vector3d d = (points[nb.index].cast<double>() - c) * inv_r;
    const Eigen::Matrix<double, 6, 1> b = basis(d.dot(frame.e0), d.dot(frame.e1));
    ata.noalias() += b * b.transpose();
    atb.noalias() += b * d.dot(frame.e2);
  }
  if (!quadratic) ata.bottomRightCorner<3, 3>().setIdentity();
  const Eigen::Matrix<double, 6, 1> coef = ata.ldlt().solve(atb);
  if (!coef.allFinite()) return std::sqrt(std::max(0.0, frame.lambda2));
  double sum = 0.0;
  for (const cloud::Neighbor& nb : neighbors) {
    const Eigen::Vector3d d = (points[nb.index].cast<double>() - c) * inv_r;
    const double u = d.dot(frame.e0), v = d.dot(frame.e1);
    const double residual = d.dot(frame.e2) - basis(u, v).dot(coef);
    const double du = coef[1] + 2.0 * coef[3] * u + coef[4] * v;
    const double dv = coef[2] + coef[4] * u + 2.0 * coef[5] * v;
    sum += residual * residual / (1.0 + du * du + dv * dv);
  }
  return r * std::sqrt(sum / (n - params));
}

}  // namespace primesh::estimate::internal
