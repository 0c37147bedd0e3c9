#include "borrowed_holes.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "polygon.h"

namespace primesh::boundary::internal {
namespace {

// A loop lies on the plane when this share of its points lie within kOnPlaneSigmas σ_k of it
// (σ_k of the data point each loop point came from): a point of the surface lies beyond 3σ with
// probability 0.003, and the share leaves room for a loop point smoothed across a corner.
constexpr double kOnPlaneSigmas = 3.0;
constexpr double kOnPlaneShare = 0.9;
// ... and inside the plane's region when this share of them do.
constexpr double kInsideShare = 0.9;
// A loop runs along one of the plane's own loops when this share of its points lie within
// kNearRadii ε_k of it: the plane has found that boundary itself (about ε inside the other
// shape's, each support ending short of the blurred edge). A hole a few ε from the plane's
// edge or from another hole comes that close at a few of its points only.
constexpr double kNearRadii = 1.0;
constexpr double kNearShare = 0.5;
// The plane's points inside the loop, against as many as its mean density would put there: a
// through-hole holds none, the foot of a boss none, and at high noise the points of the hole's
// wall nearest the plane, which the plane takes, fill its rim (a fifth of the disc at 1 % noise,
// hole radius 2.3ε).
constexpr double kEmptyShare = 0.5;

Polygon InPlane(const detect::Plane& plane, const std::vector<Eigen::Vector3d>& points) {
  Polygon out;
  out.reserve(points.size());
  for (const Eigen::Vector3d& p : points) out.push_back(detect::Parameterize(plane, p));
  return out;
}

// Whether a ray from q along +u crosses the polygon an odd number of times.
bool OddCrossings(const Polygon& polygon, const Eigen::Vector2d& q) {
  bool odd = false;
  for (size_t k = 0, j = polygon.size() - 1; k < polygon.size(); j = k++) {
    const Eigen::Vector2d& a = polygon[k];
    const Eigen::Vector2d& b = polygon[j];
    if ((a.y() > q.y()) == (b.y() > q.y())) continue;
    const double u = a.x() + (q.y() - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
    if (q.x() < u) odd = !odd;
  }
  return odd;
}

// Inside the region the loops bound: outer loops and holes nest, so the parity of all crossings.
bool InRegion(const std::vector<Polygon>& loops, const Eigen::Vector2d& q) {
  bool inside = false;
  for (const Polygon& loop : loops) inside ^= OddCrossings(loop, q);
  return inside;
}

double DistanceToLoops(const std::vector<Polygon>& loops, const Eigen::Vector2d& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const Polygon& loop : loops) {
    for (size_t k = 0; k < loop.size(); ++k) {
      const Eigen::Vector2d& a = loop[k];
      const Eigen::Vector2d d = loop[(k + 1) % loop.size()] - a;
      const double t = std::clamp((q - a).dot(d) / std::max(d.squaredNorm(), 1e-300), 0.0, 1.0);
      best = std::min(best, (q - (a + t * d)).norm());
    }
  }
  return best;
}

// The share of `loop`'s points for which `test(k)` holds.
template <typename Test>
double Share(const BoundaryLoop& loop, Test test) {
  size_t count = 0;
  for (size_t k = 0; k < loop.points.size(); ++k) count += test(k) ? 1 : 0;
  return static_cast<double>(count) / static_cast<double>(loop.points.size());
}

BoundaryLoop AsHole(const detect::Plane& plane, int32_t primitive, const BoundaryLoop& loop) {
  BoundaryLoop hole{.primitive = primitive,
                    .outer = false,
                    .points = {},
                    .radius = loop.radius,
                    .sigma = loop.sigma};
  for (const Eigen::Vector3d& p : loop.points) {
    hole.points.push_back(p - detect::SignedDistance(plane, p) * plane.normal);
  }
  // Clockwise about the normal, so that the plane's points, outside it, are on its left.
  double turning = 0.0;
  const Eigen::Vector3d& c = hole.points.front();
  for (size_t k = 1; k + 1 < hole.points.size(); ++k) {
    turning += (hole.points[k] - c).cross(hole.points[k + 1] - c).dot(plane.normal);
  }
  if (turning > 0.0) {
    std::reverse(hole.points.begin(), hole.points.end());
    std::reverse(hole.radius.begin(), hole.radius.end());
    std::reverse(hole.sigma.begin(), hole.sigma.end());
  }
  return hole;
}

}  // namespace

std::vector<BoundaryLoop> BorrowedHoles(const detect::Plane& plane, int32_t primitive,
                                        const cloud::PointCloud& cloud,
                                        const std::vector<int32_t>& labels,
                                        const std::vector<BoundaryLoop>& own,
                                        const std::vector<const BoundaryLoop*>& others) {
  std::vector<BoundaryLoop> holes;
  if (own.empty() || others.empty()) return holes;
  std::vector<Polygon> region;
  double region_area = 0.0;
  for (const BoundaryLoop& loop : own) {
    region.push_back(InPlane(plane, loop.points));
    region_area += (loop.outer ? 1.0 : -1.0) * std::abs(SignedArea(region.back()));
  }
  if (!(region_area > 0.0)) return holes;

  // Largest first: a loop inside a hole already taken is not in the region any more.
  std::vector<Polygon> shapes_of(others.size());
  std::vector<double> areas(others.size());
  for (size_t i = 0; i < others.size(); ++i) {
    shapes_of[i] = InPlane(plane, others[i]->points);
    areas[i] = std::abs(SignedArea(shapes_of[i]));
  }
  std::vector<size_t> order(others.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return areas[a] > areas[b]; });

  std::vector<Eigen::Vector2d> uv;  // the plane's points, computed once a loop gets that far
  for (size_t i : order) {
    const BoundaryLoop& loop = *others[i];
    const Polygon& polygon = shapes_of[i];
    if (loop.points.size() < 3) continue;
    const auto on_plane = [&](size_t k) {
      return std::abs(detect::SignedDistance(plane, loop.points[k])) <=
             kOnPlaneSigmas * loop.sigma[k];
    };
    if (Share(loop, on_plane) < kOnPlaneShare) continue;
    if (Share(loop, [&](size_t k) { return InRegion(region, polygon[k]); }) < kInsideShare) {
      continue;
    }
    const auto near_own = [&](size_t k) {
      return DistanceToLoops(region, polygon[k]) <= kNearRadii * loop.radius[k];
    };
    if (Share(loop, near_own) >= kNearShare) continue;
    if (uv.empty()) {
      for (size_t k = 0; k < cloud.size(); ++k) {
        if (labels[k] == primitive) {
          uv.push_back(detect::Parameterize(plane, cloud.positions[k].cast<double>()));
        }
      }
    }
    Eigen::AlignedBox2d box;
    for (const Eigen::Vector2d& q : polygon) box.extend(q);
    size_t inside = 0;
    for (const Eigen::Vector2d& q : uv) inside += box.contains(q) && OddCrossings(polygon, q);
    const double density = static_cast<double>(uv.size()) / region_area;
    if (static_cast<double>(inside) >= kEmptyShare * density * areas[i]) continue;
    holes.push_back(AsHole(plane, primitive, loop));
    region.push_back(polygon);
  }
  return holes;
}

}  // namespace primesh::boundary::internal
