// 2-opt untangling of a closed polygon (see untangle.h).
#include "untangle.h"

#include <algorithm>
#include <numeric>
#include <optional>
#include <utility>

namespace primesh::mesh::internal {
namespace {

using Eigen::Vector2d;

double Cross(const Vector2d& o, const Vector2d& a, const Vector2d& b) {
  return (a - o).x() * (b - o).y() - (a - o).y() * (b - o).x();
}

// Whether segments ab and cd cross at a point inside both (touching and overlapping do not
// count: the triangulation joins those without a new point).
bool Cross(const Vector2d& a, const Vector2d& b, const Vector2d& c, const Vector2d& d) {
  const double d1 = Cross(a, b, c), d2 = Cross(a, b, d);
  const double d3 = Cross(c, d, a), d4 = Cross(c, d, b);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

// The first crossing pair of edges (positions i < j in `order`; edge k runs from order[k] to
// order[k + 1]), by a sweep over the edges sorted by their lowest x.
std::optional<std::pair<size_t, size_t>> FirstCrossing(const std::vector<Vector2d>& p,
                                                       const std::vector<int>& order) {
  const size_t n = order.size();
  auto from = [&](size_t k) -> const Vector2d& { return p[order[k]]; };
  auto to = [&](size_t k) -> const Vector2d& { return p[order[(k + 1) % n]]; };
  std::vector<size_t> edges(n);
  std::iota(edges.begin(), edges.end(), 0);
  auto low = [&](size_t k) { return std::min(from(k).x(), to(k).x()); };
  std::sort(edges.begin(), edges.end(), [&](size_t a, size_t b) { return low(a) < low(b); });
  for (size_t s = 0; s < n; ++s) {
    const size_t e = edges[s];
    const double high = std::max(from(e).x(), to(e).x());
    for (size_t t = s + 1; t < n && low(edges[t]) <= high; ++t) {
      const size_t f = edges[t];
      const size_t i = std::min(e, f), j = std::max(e, f);
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // they share a vertex
      if (Cross(from(i), to(i), from(j), to(j))) return std::make_pair(i, j);
    }
  }
  return std::nullopt;
}

}  // namespace

std::vector<int> UntangledOrder(const std::vector<Vector2d>& polygon, size_t* crossings) {
  std::vector<int> order(polygon.size());
  std::iota(order.begin(), order.end(), 0);
  size_t moves = 0;
  // Each move shortens the perimeter, so the loop ends; the bound only guards against
  // rounding making two moves undo each other.
  for (size_t limit = 4 * order.size(); moves < limit; ++moves) {
    const std::optional<std::pair<size_t, size_t>> hit = FirstCrossing(polygon, order);
    if (!hit) break;
    const auto [i, j] = *hit;
    // Edges i (a → b) and j (c → d) become a → c and b → d: the arc b … c reversed, or
    // equivalently the arc d … a, whichever is shorter.
    const size_t n = order.size(), inner = j - i, outer = n - inner;
    if (inner <= outer) {
      std::reverse(order.begin() + static_cast<std::ptrdiff_t>(i + 1),
                   order.begin() + static_cast<std::ptrdiff_t>(j + 1));
    } else {
      // Rotate so that the arc d … a is contiguous, then reverse it.
      std::rotate(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(j + 1), order.end());
      std::reverse(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(outer));
    }
  }
  if (crossings) *crossings = moves;
  return order;
}

}  // namespace primesh::mesh::internal
