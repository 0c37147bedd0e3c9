// Internal to detect: the connectivity bitmap of Efficient RANSAC — a shape's support is reduced
// to the largest connected component of the cells its points occupy in the shape's 2D parameter
// domain, so that one shape does not claim disjoint patches (two walls of one plane, two pipes of
// one cylinder surface).
#ifndef PRIMESH_DETECT_BITMAP_H_
#define PRIMESH_DETECT_BITMAP_H_

#include <cstdint>
#include <span>
#include <vector>

#include "Eigen/Core"
#include "absl/container/flat_hash_set.h"

namespace primesh::detect::internal {

// Square cells of edge `cell` over the parameter domain; a non-zero period wraps that axis, with
// a whole number of (slightly stretched) cells per period so that the seam falls on a border.
class CellGrid {
 public:
  CellGrid(double cell, const Eigen::Vector2d& periods);
  // The cell of uv, wrapped.
  std::pair<int64_t, int64_t> Cell(const Eigen::Vector2d& uv) const;
  // The cell (x + dx, y + dy), wrapped.
  std::pair<int64_t, int64_t> Offset(std::pair<int64_t, int64_t> c, int dx, int dy) const;
  static uint64_t Key(std::pair<int64_t, int64_t> c) {
    return (static_cast<uint64_t>(c.first) << 32) ^ static_cast<uint64_t>(c.second & 0xffffffff);
  }

 private:
  int64_t wrap_[2] = {0, 0};
  double size_[2];
};

// The positions (into `uv`) of the points in the largest 8-connected component of the occupied
// cells, in increasing order. Ties between components go to the one found first in point order.
std::vector<uint32_t> LargestComponent(std::span<const Eigen::Vector2d> uv, const CellGrid& grid);

// The mean number of points in the cells the points `uv` occupy (0 for none).
double PointsPerOccupiedCell(std::span<const Eigen::Vector2d> uv, const CellGrid& grid);

// The cells a shape's points occupy, to tell whether another point lies on or next to them.
class OccupiedCells {
 public:
  OccupiedCells(std::span<const Eigen::Vector2d> uv, CellGrid grid);
  // True when the cell of uv or one of its 8 neighbours is occupied.
  bool Near(const Eigen::Vector2d& uv) const;

 private:
  CellGrid grid_;
  absl::flat_hash_set<uint64_t> cells_;
};

}  // namespace primesh::detect::internal

#endif  // PRIMESH_DETECT_BITMAP_H_
