#include "outline.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <queue>
#include <unordered_map>
#include <utility>

#include "polygon.h"

namespace primesh::boundary::internal {
namespace {

// Grids beyond this many cells get coarser cells: the fallback is for one plane of a scan.
constexpr double kMaxCells = 4e6;

class Grid {
 public:
  Grid(int width, int height) : width_(width), height_(height), cells_(width * height, 0) {}
  int width() const { return width_; }
  int height() const { return height_; }
  bool Get(int x, int y) const {
    return x >= 0 && y >= 0 && x < width_ && y < height_ && cells_[y * width_ + x];
  }
  void Set(int x, int y, bool value) { cells_[y * width_ + x] = value; }

  // Each cell set when any of its 8 neighbours (and itself) is, or, with `all`, when all are.
  Grid Morph(bool all) const {
    Grid out(width_, height_);
    for (int y = 0; y < height_; ++y) {
      for (int x = 0; x < width_; ++x) {
        bool any = false, every = true;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const bool v = Get(x + dx, y + dy);
            any |= v;
            every &= v;
          }
        }
        out.Set(x, y, all ? every : any);
      }
    }
    return out;
  }

  // The largest 4-connected set of set cells.
  Grid LargestComponent() const {
    std::vector<int> component(cells_.size(), -1);
    int best = -1;
    size_t best_size = 0;
    for (int start = 0; start < width_ * height_; ++start) {
      if (!cells_[start] || component[start] >= 0) continue;
      const int id = start;
      size_t size = 0;
      std::queue<int> queue;
      queue.push(start);
      component[start] = id;
      while (!queue.empty()) {
        const int c = queue.front();
        queue.pop();
        ++size;
        const int x = c % width_, y = c / width_;
        for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
          if (!Get(x + dx, y + dy)) continue;
          const int n = (y + dy) * width_ + (x + dx);
          if (component[n] < 0) {
            component[n] = id;
            queue.push(n);
          }
        }
      }
      if (size > best_size) {
        best_size = size;
        best = id;
      }
    }
    Grid out(width_, height_);
    for (size_t c = 0; c < cells_.size(); ++c) out.cells_[c] = component[c] == best && best >= 0;
    return out;
  }

 private:
  int width_, height_;
  std::vector<uint8_t> cells_;
};

struct Edge {
  int x0, y0, x1, y1;
};

// The closed polygons round the set cells, each cell on the left of its edges (outer boundaries
// counter-clockwise, holes clockwise), in grid corner coordinates. Where two loops touch at a
// corner the trace turns left, which keeps every loop simple.
std::vector<std::vector<Eigen::Vector2d>> TraceOutlines(const Grid& grid) {
  std::vector<Edge> edges;
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      if (!grid.Get(x, y)) continue;
      if (!grid.Get(x, y - 1)) edges.push_back({x, y, x + 1, y});
      if (!grid.Get(x + 1, y)) edges.push_back({x + 1, y, x + 1, y + 1});
      if (!grid.Get(x, y + 1)) edges.push_back({x + 1, y + 1, x, y + 1});
      if (!grid.Get(x - 1, y)) edges.push_back({x, y + 1, x, y});
    }
  }
  auto key = [&](int x, int y) { return static_cast<int64_t>(y) * (grid.width() + 2) + x; };
  std::unordered_map<int64_t, std::array<int, 2>> leaving;
  for (int e = 0; e < static_cast<int>(edges.size()); ++e) {
    auto [it, fresh] =
        leaving.try_emplace(key(edges[e].x0, edges[e].y0), std::array<int, 2>{-1, -1});
    it->second[it->second[0] < 0 ? 0 : 1] = e;
  }
  std::vector<uint8_t> used(edges.size(), 0);
  std::vector<std::vector<Eigen::Vector2d>> loops;
  for (int start = 0; start < static_cast<int>(edges.size()); ++start) {
    if (used[start]) continue;
    std::vector<Eigen::Vector2d> loop;
    int e = start;
    while (e >= 0 && !used[e]) {
      used[e] = 1;
      const Edge& a = edges[e];
      loop.emplace_back(a.x0, a.y0);
      const std::array<int, 2>& next = leaving.at(key(a.x1, a.y1));
      int pick = -1;
      for (int candidate : next) {
        if (candidate < 0 || used[candidate]) continue;
        const Edge& b = edges[candidate];
        // The cross product of the two directions: positive for a left turn.
        const int turn = (a.x1 - a.x0) * (b.y1 - b.y0) - (a.y1 - a.y0) * (b.x1 - b.x0);
        if (pick < 0 || turn > 0) pick = candidate;
      }
      e = pick;
    }
    if (loop.size() >= 4) loops.push_back(std::move(loop));
  }
  return loops;
}

// Two passes of (1, 2, 1) / 4 round the loop: the staircase of cell edges becomes a line while a
// corner moves by a quarter cell.
void Smooth(std::vector<Eigen::Vector2d>& p) {
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<Eigen::Vector2d> q(p.size());
    for (size_t k = 0; k < p.size(); ++k) {
      q[k] = 0.25 * (p[(k + p.size() - 1) % p.size()] + 2.0 * p[k] + p[(k + 1) % p.size()]);
    }
    p = std::move(q);
  }
}

// The outline grid's cell: `cell_factor` × the median ε_k of the points.
double OutlineCell(std::vector<float> radius, double cell_factor) {
  std::nth_element(radius.begin(), radius.begin() + radius.size() / 2, radius.end());
  return cell_factor * radius[radius.size() / 2];
}

// The outline loops of the largest connected part of the points at 2D coordinates `uv` (lengths
// on the surface), on a grid of cells of `cell` (coarser when that would be too many cells), in
// uv; each loop with the points on its left, and whether it is outer (counter-clockwise).
std::vector<std::pair<std::vector<Eigen::Vector2d>, bool>> OutlineInUv(
    const std::vector<Eigen::Vector2d>& uv, double cell, int min_loop_points) {
  Eigen::Vector2d lo(INFINITY, INFINITY), hi(-INFINITY, -INFINITY);
  for (const Eigen::Vector2d& p : uv) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const Eigen::Vector2d extent = hi - lo;
  if (!(cell > 0.0) || !extent.allFinite()) return {};
  const double cells = (extent.x() / cell + 1) * (extent.y() / cell + 1);
  if (cells > kMaxCells) cell *= std::sqrt(cells / kMaxCells);
  // One empty cell of margin on every side, so that closing never touches the edge.
  const int width = static_cast<int>(extent.x() / cell) + 3;
  const int height = static_cast<int>(extent.y() / cell) + 3;
  Grid occupied(width, height);
  for (const Eigen::Vector2d& p : uv) {
    occupied.Set(static_cast<int>((p.x() - lo.x()) / cell) + 1,
                 static_cast<int>((p.y() - lo.y()) / cell) + 1, true);
  }
  const Grid region = occupied.Morph(false).Morph(true).LargestComponent();
  std::vector<std::pair<std::vector<Eigen::Vector2d>, bool>> out;
  for (std::vector<Eigen::Vector2d>& loop : TraceOutlines(region)) {
    const bool outer = SignedArea(loop) > 0.0;
    if (!outer && static_cast<int>(loop.size()) < min_loop_points) continue;
    Smooth(loop);
    for (Eigen::Vector2d& c : loop) c = lo + (c - Eigen::Vector2d::Ones()) * cell;
    out.push_back({std::move(loop), outer});
  }
  return out;
}

}  // namespace

std::vector<OutlineLoop> PlaneOutline(const detect::Plane& plane, const ShapePoints& points,
                                      double cell_factor, int min_loop_points) {
  if (points.size() < 3) return {};
  const Eigen::Vector3d n = plane.normal.normalized();
  const Eigen::Vector3d e0 = n.unitOrthogonal(), e1 = n.cross(e0);
  std::vector<Eigen::Vector2d> uv(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    uv[k] = {points.position[k].dot(e0), points.position[k].dot(e1)};
  }
  std::vector<OutlineLoop> out;
  const double offset = -plane.d;  // the plane's points satisfy n · x = −d
  const double cell = OutlineCell(points.radius, cell_factor);
  for (auto& [loop, outer] : OutlineInUv(uv, cell, min_loop_points)) {
    OutlineLoop o{.points = {}, .outer = outer};
    for (const Eigen::Vector2d& c : loop) o.points.push_back(c.x() * e0 + c.y() * e1 + offset * n);
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<OutlineLoop> CylinderOutline(const detect::Cylinder& cylinder,
                                         const ShapePoints& points, double cell_factor,
                                         int min_loop_points) {
  if (points.size() < 3 || !(cylinder.radius > 0.0)) return {};
  const Eigen::Vector3d a = cylinder.axis.normalized();
  const Eigen::Vector3d e0 = a.unitOrthogonal(), e1 = a.cross(e0);
  const double r = cylinder.radius;
  std::vector<double> angle(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d q = points.position[k] - cylinder.axis_point;
    angle[k] = std::atan2(q.dot(e1), q.dot(e0));
  }
  // The patch is cut open in the widest gap between its points' angles; a band round the whole
  // axis (no gap of two cells) has no outline of this kind.
  std::vector<double> sorted = angle;
  std::sort(sorted.begin(), sorted.end());
  double gap = sorted.front() + 2.0 * std::numbers::pi - sorted.back(),
         cut = sorted.back() + 0.5 * gap;
  for (size_t k = 1; k < sorted.size(); ++k) {
    if (sorted[k] - sorted[k - 1] > gap) {
      gap = sorted[k] - sorted[k - 1];
      cut = 0.5 * (sorted[k] + sorted[k - 1]);
    }
  }
  const double cell = OutlineCell(points.radius, cell_factor);
  if (gap * r < 2.0 * cell) return {};
  // u = r · angle runs so that (u, height) turns counter-clockwise about the shape's normal.
  const Eigen::Vector3d q0 = points.position[0] - cylinder.axis_point;
  const Eigen::Vector3d radial0 = (q0 - q0.dot(a) * a).normalized();
  const double sign = points.normal[0].dot(radial0) >= 0.0 ? 1.0 : -1.0;
  std::vector<Eigen::Vector2d> uv(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    const double unwrapped =
        cut + std::fmod(angle[k] - cut + 4.0 * std::numbers::pi, 2.0 * std::numbers::pi);
    uv[k] = {sign * r * unwrapped, (points.position[k] - cylinder.axis_point).dot(a)};
  }
  std::vector<OutlineLoop> out;
  for (auto& [loop, outer] : OutlineInUv(uv, cell, min_loop_points)) {
    OutlineLoop o{.points = {}, .outer = outer};
    for (const Eigen::Vector2d& c : loop) {
      const double t = sign * c.x() / r;
      o.points.push_back(cylinder.axis_point + c.y() * a +
                         r * (std::cos(t) * e0 + std::sin(t) * e1));
    }
    out.push_back(std::move(o));
  }
  return out;
}

std::vector<OutlineLoop> ConeOutline(const detect::Cone& cone, const ShapePoints& points,
                                     double cell_factor, int min_loop_points) {
  const double tan_a = std::tan(cone.half_angle);
  if (points.size() < 3 || !(tan_a > 0.0) || !std::isfinite(tan_a)) return {};
  // The nappe seen along its axis: one-to-one, with no seam to cut; radial lengths shrink by
  // sin α, which only closes gaps. e0 × e1 = −axis, so that counter-clockwise in (u, v) is
  // counter-clockwise about the outward normal cos α · radial − sin α · axis.
  const Eigen::Vector3d a = cone.axis.normalized();
  const Eigen::Vector3d e0 = a.unitOrthogonal(), e1 = e0.cross(a);
  std::vector<Eigen::Vector2d> uv(points.size());
  for (size_t k = 0; k < points.size(); ++k) {
    const Eigen::Vector3d q = points.position[k] - cone.apex;
    uv[k] = {q.dot(e0), q.dot(e1)};
  }
  std::vector<OutlineLoop> out;
  for (auto& [loop, outer] :
       OutlineInUv(uv, OutlineCell(points.radius, cell_factor), min_loop_points)) {
    // A loop round the axis (round the apex in the view) bounds a band or a cap: outer.
    double turn = 0.0;
    for (size_t k = 0; k < loop.size(); ++k) {
      const Eigen::Vector2d& p = loop[k];
      const Eigen::Vector2d& q = loop[(k + 1) % loop.size()];
      turn += std::atan2(p.x() * q.y() - p.y() * q.x(), p.dot(q));
    }
    OutlineLoop o{.points = {}, .outer = outer || std::abs(turn) > std::numbers::pi};
    for (const Eigen::Vector2d& c : loop) {
      o.points.push_back(cone.apex + (c.norm() / tan_a) * a + c.x() * e0 + c.y() * e1);
    }
    out.push_back(std::move(o));
  }
  return out;
}

}  // namespace primesh::boundary::internal
