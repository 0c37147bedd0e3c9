#include "candidates.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "Eigen/Eigenvalues"
#include "primesh/cloud/kd_tree.h"

namespace primesh::boundary::internal {
namespace {

void TangentBasis(const Eigen::Vector3d& n, Eigen::Vector3d* b1, Eigen::Vector3d* b2) {
  const Eigen::Vector3d helper =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  *b1 = n.cross(helper).normalized();
  *b2 = n.cross(*b1);
}

std::vector<Eigen::Vector3f> ToFloat(const std::vector<Eigen::Vector3d>& p) {
  std::vector<Eigen::Vector3f> out(p.size());
  for (size_t i = 0; i < p.size(); ++i) out[i] = p[i].cast<float>();
  return out;
}

Eigen::Vector3d Project(const detect::Shape& shape, const Eigen::Vector3d& p) {
  return p - detect::SignedDistance(shape, p) * detect::NormalAt(shape, p);
}

// The outward direction of point k when it is a candidate: the middle of the longest run of
// empty sectors around it (the side without data); zero when it is no candidate.
Eigen::Vector3d OutwardIfBoundary(const ShapePoints& points, uint32_t k,
                                  const std::vector<cloud::Neighbor>& neighbors,
                                  const BoundaryOptions& options) {
  const int sectors = options.sectors;
  Eigen::Vector3d b1, b2;
  TangentBasis(points.normal[k], &b1, &b2);
  std::vector<uint8_t> occupied(sectors, 0);
  const double width = 2.0 * std::numbers::pi / sectors;
  int filled = 0;
  for (const cloud::Neighbor& nb : neighbors) {
    if (nb.index == k) continue;
    const Eigen::Vector3d d = points.position[nb.index] - points.position[k];
    const double x = d.dot(b1), y = d.dot(b2);
    if (x == 0.0 && y == 0.0) continue;
    const double angle = std::atan2(y, x) + std::numbers::pi;  // [0, 2π]
    uint8_t& sector = occupied[std::min(sectors - 1, static_cast<int>(angle / width))];
    filled += !sector;
    sector = 1;
    // Every sector holds a neighbour: an interior point, whatever the rest of its hundreds of
    // neighbours (at 2 % noise ε is wide) would add.
    if (filled == sectors) return Eigen::Vector3d::Zero();
  }
  // The longest circular run of empty sectors.
  int best_length = 0, best_start = 0;
  for (int start = 0; start < sectors; ++start) {
    if (occupied[start] || !occupied[(start + sectors - 1) % sectors]) continue;
    int length = 0;
    while (length < sectors && !occupied[(start + length) % sectors]) ++length;
    if (length > best_length) best_length = length, best_start = start;
  }
  if (std::none_of(occupied.begin(), occupied.end(), [](uint8_t o) { return o; })) {
    return Eigen::Vector3d::Zero();  // isolated: no direction to speak of
  }
  if (best_length < options.min_empty_adjacent_sectors) return Eigen::Vector3d::Zero();
  const double middle = (best_start + 0.5 * best_length) * width - std::numbers::pi;
  return std::cos(middle) * b1 + std::sin(middle) * b2;
}

// Greedy thinning in index order: a candidate is kept unless a kept one lies within
// prune_radius_factor · its ε.
std::vector<uint32_t> Prune(const std::vector<Eigen::Vector3d>& position,
                            const std::vector<float>& radius, double factor) {
  const std::vector<Eigen::Vector3f> p = ToFloat(position);
  const cloud::KdTree tree(p);
  std::vector<uint8_t> removed(p.size(), 0);
  std::vector<uint32_t> kept;
  std::vector<cloud::Neighbor> near;
  for (uint32_t c = 0; c < p.size(); ++c) {
    if (removed[c]) continue;
    kept.push_back(c);
    tree.Radius(p[c], static_cast<float>(factor * radius[c]), near, cloud::NeighborOrder::kAny);
    for (const cloud::Neighbor& nb : near) {
      if (nb.index > c) removed[nb.index] = 1;
    }
  }
  return kept;
}

}  // namespace

ShapePoints ProjectOntoShape(const detect::Shape& shape, const cloud::PointCloud& cloud,
                             const estimate::PointEstimates& estimates,
                             const std::vector<int32_t>& labels, int32_t primitive) {
  ShapePoints out;
  for (size_t k = 0; k < cloud.size(); ++k) {
    if (labels[k] != primitive) continue;
    const Eigen::Vector3d q = Project(shape, cloud.positions[k].cast<double>());
    out.position.push_back(q);
    out.normal.push_back(detect::NormalAt(shape, q));
    out.radius.push_back(estimates.radius[k]);
    out.sigma.push_back(estimates.sigma[k]);
  }
  return out;
}

CandidateSet FindCandidates(const detect::Shape& shape, const ShapePoints& points,
                            const BoundaryOptions& options) {
  CandidateSet result;
  if (points.size() < 3) return result;
  const std::vector<Eigen::Vector3f> p = ToFloat(points.position);
  const cloud::KdTree tree(p);

  std::vector<Eigen::Vector3d> raw_position, raw_outward;
  std::vector<float> raw_radius, raw_sigma;
  std::vector<cloud::Neighbor> neighbors;
  for (uint32_t k = 0; k < points.size(); ++k) {
    tree.Radius(p[k], static_cast<float>(options.neighbor_radius_factor * points.radius[k]),
                neighbors, cloud::NeighborOrder::kAny);
    const Eigen::Vector3d outward = OutwardIfBoundary(points, k, neighbors, options);
    if (outward.isZero()) continue;
    raw_position.push_back(points.position[k]);
    raw_outward.push_back(outward);
    raw_radius.push_back(points.radius[k]);
    raw_sigma.push_back(points.sigma[k]);
  }
  if (raw_position.empty()) return result;
  const std::vector<uint32_t> kept = Prune(raw_position, raw_radius, options.prune_radius_factor);
  result.pruned = raw_position.size() - kept.size();

  std::vector<Eigen::Vector3d> kept_position;
  for (uint32_t c : kept) kept_position.push_back(raw_position[c]);
  const std::vector<Eigen::Vector3f> kp = ToFloat(kept_position);
  const cloud::KdTree kept_tree(kp);
  std::vector<cloud::Neighbor> nearest;
  for (size_t j = 0; j < kept.size(); ++j) {
    const uint32_t c = kept[j];
    const Eigen::Vector3d& x0 = raw_position[c];
    const Eigen::Vector3d n = detect::NormalAt(shape, x0);
    kept_tree.Knn(kp[j], options.smoothing_neighbors + 1, nearest);
    // The local direction of the candidates: the main axis of their spread in the tangent plane.
    Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
    double h2 = 0.0;
    for (const cloud::Neighbor& nb : nearest) {
      Eigen::Vector3d d = kept_position[nb.index] - x0;
      d -= d.dot(n) * n;
      scatter += d * d.transpose();
      h2 = std::max<double>(h2, nb.squared_distance);
    }
    Eigen::Vector3d t;
    if (nearest.size() >= 2 && h2 > 0.0) {
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter);
      t = solver.eigenvectors().col(2);
      t -= t.dot(n) * n;
    } else {
      t = n.cross(raw_outward[c]);
    }
    t.normalize();
    Eigen::Vector3d side = n.cross(t);
    // Moving least squares (§2.3): the weighted quadratic y = a + b·x + c·x² through the
    // candidates in the (t, side) frame; the candidate moves to x = 0 on it, its tangent follows
    // the slope there.
    Eigen::Vector3d smoothed = x0, tangent = t;
    if (nearest.size() >= 4 && h2 > 0.0) {
      Eigen::Matrix3d ata = Eigen::Matrix3d::Zero();
      Eigen::Vector3d atb = Eigen::Vector3d::Zero();
      for (const cloud::Neighbor& nb : nearest) {
        const Eigen::Vector3d d = kept_position[nb.index] - x0;
        const double x = d.dot(t), y = d.dot(side);
        const double w = std::exp(-static_cast<double>(nb.squared_distance) / h2);
        const Eigen::Vector3d row(1.0, x, x * x);
        ata += w * row * row.transpose();
        atb += w * y * row;
      }
      const Eigen::Vector3d coef = ata.ldlt().solve(atb);
      if (coef.allFinite()) {
        smoothed = Project(shape, x0 + coef[0] * side);
        tangent = (t + coef[1] * side).normalized();
      }
    }
    const Eigen::Vector3d normal = detect::NormalAt(shape, smoothed);
    tangent -= tangent.dot(normal) * normal;
    tangent.normalize();
    // The data on the left: normal × tangent points away from the empty side.
    if (normal.cross(tangent).dot(raw_outward[c]) > 0.0) tangent = -tangent;
    result.candidates.push_back({smoothed, normal, tangent, raw_radius[c], raw_sigma[c]});
  }
  return result;
}

}  // namespace primesh::boundary::internal
