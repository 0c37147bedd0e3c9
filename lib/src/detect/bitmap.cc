#include "bitmap.h"

#include <cmath>
#include <numeric>

#include "absl/container/flat_hash_map.h"

namespace primesh::detect::internal {
namespace {

struct DisjointSets {
  explicit DisjointSets(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  uint32_t Find(uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void Union(uint32_t a, uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);  // the first found represents
  }
  std::vector<uint32_t> parent;
};

int64_t Wrap(int64_t c, int64_t period) {
  return period > 0 ? ((c % period) + period) % period : c;
}

}  // namespace

CellGrid::CellGrid(double cell, const Eigen::Vector2d& periods) : size_{cell, cell} {
  for (int a = 0; a < 2; ++a) {
    if (periods[a] > 0.0) {
      wrap_[a] = std::max<int64_t>(1, std::llround(periods[a] / cell));
      size_[a] = periods[a] / static_cast<double>(wrap_[a]);
    }
  }
}

std::pair<int64_t, int64_t> CellGrid::Cell(const Eigen::Vector2d& uv) const {
  return {Wrap(static_cast<int64_t>(std::floor(uv.x() / size_[0])), wrap_[0]),
          Wrap(static_cast<int64_t>(std::floor(uv.y() / size_[1])), wrap_[1])};
}

std::pair<int64_t, int64_t> CellGrid::Offset(std::pair<int64_t, int64_t> c, int dx, int dy) const {
  return {Wrap(c.first + dx, wrap_[0]), Wrap(c.second + dy, wrap_[1])};
}

std::vector<uint32_t> LargestComponent(std::span<const Eigen::Vector2d> uv, const CellGrid& grid) {
  if (uv.empty()) return {};
  absl::flat_hash_map<uint64_t, uint32_t> cells;
  std::vector<std::pair<int64_t, int64_t>> cell_coords;
  std::vector<uint32_t> cell_of(uv.size());
  for (size_t i = 0; i < uv.size(); ++i) {
    const auto c = grid.Cell(uv[i]);
    auto [it, inserted] =
        cells.try_emplace(CellGrid::Key(c), static_cast<uint32_t>(cell_coords.size()));
    if (inserted) cell_coords.push_back(c);
    cell_of[i] = it->second;
  }
  DisjointSets sets(cell_coords.size());
  for (uint32_t c = 0; c < cell_coords.size(); ++c) {
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        if (dx == 0 && dy == 0) continue;
        const auto it = cells.find(CellGrid::Key(grid.Offset(cell_coords[c], dx, dy)));
        if (it != cells.end()) sets.Union(c, it->second);
      }
    }
  }
  std::vector<uint32_t> count(cell_coords.size(), 0);
  for (uint32_t c : cell_of) ++count[sets.Find(c)];
  uint32_t best = 0;
  for (uint32_t c = 0; c < count.size(); ++c) {
    if (count[c] > count[best]) best = c;
  }
  std::vector<uint32_t> component;
  component.reserve(count[best]);
  for (uint32_t i = 0; i < uv.size(); ++i) {
    if (sets.Find(cell_of[i]) == best) component.push_back(i);
  }
  return component;
}

double PointsPerOccupiedCell(std::span<const Eigen::Vector2d> uv, const CellGrid& grid) {
  absl::flat_hash_set<uint64_t> cells;
  for (const Eigen::Vector2d& p : uv) cells.insert(CellGrid::Key(grid.Cell(p)));
  return cells.empty() ? 0.0 : static_cast<double>(uv.size()) / static_cast<double>(cells.size());
}

OccupiedCells::OccupiedCells(std::span<const Eigen::Vector2d> uv, CellGrid grid) : grid_(grid) {
  for (const Eigen::Vector2d& p : uv) cells_.insert(CellGrid::Key(grid_.Cell(p)));
}

bool OccupiedCells::Near(const Eigen::Vector2d& uv) const {
  const auto c = grid_.Cell(uv);
  for (int dx = -1; dx <= 1; ++dx) {
    for (int dy = -1; dy <= 1; ++dy) {
      if (cells_.contains(CellGrid::Key(grid_.Offset(c, dx, dy)))) return true;
    }
  }
  return false;
}

}  // namespace primesh::detect::internal
