// §2.5: regions, their charts and boundaries, the triangulation of each, and the stitching.
#include "primesh/mesh/mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <numbers>
#include <unordered_map>

#include "Eigen/Geometry"
#include "absl/strings/str_cat.h"
#include "charts.h"
#include "primesh/core/absl_compat.h"
#include "repair.h"
#include "triangulate.h"
#include "unanswered.h"
#include "untangle.h"

namespace primesh::mesh {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;
using internal::Chart;

constexpr double kTwoPi = 2.0 * std::numbers::pi;
// Regions closing over a pole whose tangent cone's half-angle has a sine above this are meshed in
// polar coordinates, below it in the development (see ShapeMesher::Run).
constexpr double kPolarCapSine = 0.5;

bool Less(const Vector3d& a, const Vector3d& b) {
  return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
}

// Exact position → global vertex: the weld.
struct PositionHash {
  size_t operator()(const Vector3d& p) const {
    uint64_t h = 1469598103934665603ull;
    for (int i = 0; i < 3; ++i) {
      uint64_t bits;
      const double v = p[i] == 0.0 ? 0.0 : p[i];  // −0 and +0 weld
      std::memcpy(&bits, &v, sizeof bits);
      h = (h ^ bits) * 1099511628211ull;
    }
    return h;
  }
};
struct PositionEqual {
  bool operator()(const Vector3d& a, const Vector3d& b) const { return a == b; }
};

// A curve after thinning and subdivision: points and whether the edge to the next is free (on
// no neighbour).
struct Boundary {
  int primitive = -1;
  std::vector<Vector3d> points;
  std::vector<uint8_t> free_edge;
};

double SegmentDistance(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  return (p - a - t * ab).norm();
}

// Douglas–Peucker on points[first..last] (indices into a cyclic sequence given as a vector).
void Simplify(const std::vector<Vector3d>& run, size_t first, size_t last, double tolerance,
              std::vector<uint8_t>& keep) {
  if (last <= first + 1) return;
  double worst = -1;
  size_t at = first;
  for (size_t k = first + 1; k < last; ++k) {
    const double d = SegmentDistance(run[k], run[first], run[last]);
    if (d > worst) worst = d, at = k;
  }
  if (worst > tolerance) {
    keep[at] = 1;
    Simplify(run, first, at, tolerance, keep);
    Simplify(run, at, last, tolerance, keep);
  }
}

// The curve thinned and subdivided so that a run two shapes share comes out the same from both:
// runs are cut at anchors (corners and changes of neighbour), each run is simplified in a
// canonical direction (from its lexicographically smaller end) and every edge longer than its
// shapes' edge length is split into equal parts, interpolated from the smaller end.
struct RunKey {
  int a, b;
  Vector3d lo, second, hi;  // the ends, and the point after `lo` (a loop's two halves share ends)
  bool operator<(const RunKey& o) const {
    if (a != o.a || b != o.b) return std::make_pair(a, b) < std::make_pair(o.a, o.b);
    if (lo != o.lo) return Less(lo, o.lo);
    if (second != o.second) return Less(second, o.second);
    return Less(hi, o.hi);
  }
};
using SharedRuns = std::map<RunKey, std::vector<Vector3d>>;

Boundary Resample(const optimize::Curve& curve, const std::vector<double>& edge_length,
                  double tolerance, SharedRuns& shared_runs) {
  // Consecutive duplicates removed first.
  std::vector<Vector3d> p;
  std::vector<std::vector<int>> adj;
  for (size_t k = 0; k < curve.points.size(); ++k) {
    if (!p.empty() && curve.points[k] == p.back()) continue;
    p.push_back(curve.points[k]);
    adj.push_back(curve.kinds[k] == optimize::PointKind::kRegular ? std::vector<int>{}
                                                                  : curve.adjacent[k]);
  }
  while (p.size() > 1 && p.front() == p.back()) p.pop_back(), adj.pop_back();
  Boundary out;
  out.primitive = curve.primitive;
  const size_t n = p.size();
  if (n < 3) return out;
  auto shared_with = [&](size_t a, size_t b) {
    std::vector<int> s;
    std::set_intersection(adj[a].begin(), adj[a].end(), adj[b].begin(), adj[b].end(),
                          std::back_inserter(s));
    return s;
  };
  std::vector<uint8_t> anchor(n, 0);
  for (size_t k = 0; k < n; ++k) {
    const size_t prev = (k + n - 1) % n, next = (k + 1) % n;
    if (adj[k].size() >= 2 || adj[k] != adj[prev] || adj[k] != adj[next]) anchor[k] = 1;
  }
  if (std::find(anchor.begin(), anchor.end(), 1) == anchor.end()) {
    // A uniform loop: anchors that depend only on the point set, the smallest point and the
    // point furthest from it.
    size_t a = 0;
    for (size_t k = 1; k < n; ++k) {
      if (Less(p[k], p[a])) a = k;
    }
    size_t b = a;
    double far = -1;
    for (size_t k = 0; k < n; ++k) {
      if ((p[k] - p[a]).squaredNorm() > far) far = (p[k] - p[a]).squaredNorm(), b = k;
    }
    anchor[a] = anchor[b] = 1;
  }
  size_t start = 0;
  while (!anchor[start]) ++start;
  for (size_t s = 0; s < n;) {
    const size_t from = (start + s) % n;
    size_t len = 1;
    while (!anchor[(from + len) % n]) ++len;
    std::vector<Vector3d> run(len + 1);
    for (size_t k = 0; k <= len; ++k) run[k] = p[(from + k) % n];
    // The neighbour the run lies on: the one its first edge shares (−1 for a free run).
    const std::vector<int> shared = shared_with(from, (from + 1) % n);
    const int j = shared.empty() ? -1 : shared.front();
    const bool reversed = Less(run.back(), run.front());
    if (reversed) std::reverse(run.begin(), run.end());
    const RunKey key{std::min(curve.primitive, j), std::max(curve.primitive, j), run.front(),
                     run[1], run.back()};
    std::vector<Vector3d> canonical;
    if (auto it = j >= 0 ? shared_runs.find(key) : shared_runs.end(); it != shared_runs.end()) {
      canonical = it->second;  // the neighbour resampled this run already: the same points
    } else {
      std::vector<uint8_t> keep(len + 1, tolerance > 0 ? 0 : 1);
      keep[0] = keep[len] = 1;
      if (tolerance > 0) Simplify(run, 0, len, tolerance, keep);
      double h = edge_length[curve.primitive];
      for (int i : shared) h = std::min(h, edge_length[i]);
      for (size_t k = 0; k < len;) {
        size_t next = k + 1;
        while (!keep[next]) ++next;
        const Vector3d &lo = run[k], &hi = run[next];
        const int pieces = std::max(1, static_cast<int>(std::ceil((hi - lo).norm() / h - 1e-9)));
        for (int m = 0; m < pieces; ++m) {
          canonical.push_back(m == 0 ? lo : lo + (hi - lo) * (static_cast<double>(m) / pieces));
        }
        k = next;
      }
      canonical.push_back(run.back());
      if (j >= 0) shared_runs.emplace(key, canonical);
    }
    if (reversed) std::reverse(canonical.begin(), canonical.end());
    for (size_t k = 0; k + 1 < canonical.size(); ++k) {
      out.points.push_back(canonical[k]);
      out.free_edge.push_back(j < 0);
    }
    s += len;
  }
  return out;
}

// Removes the folds of a boundary: points where the curve turns back on itself (an angle below
// about 0.06°). ShareRuns merges both sides of a curve into one sequence, and where a side's
// loop ran out along its neighbour and back, both sides hold the same zero-width spike; each
// side's triangulation then fills it with slivers, and the weld glues them together (edges with
// four faces). A spike bounds no area, so removing its tip, and the new tips in turn, loses
// nothing; it depends only on the points, so both sides remove the same ones.
void RemoveSpikes(Boundary& b) {
  constexpr double kSine = 1e-3;
  std::vector<Vector3d>& p = b.points;
  std::vector<uint8_t>& free_edge = b.free_edge;
  bool changed = true;
  while (changed && p.size() >= 3) {
    changed = false;
    for (size_t k = 0; k < p.size() && p.size() >= 3;) {
      const size_t n = p.size(), prev = (k + n - 1) % n, next = (k + 1) % n;
      const Vector3d a = p[prev] - p[k], c = p[next] - p[k];
      // A repeated point (both sides of a spike resampled onto the same place) goes too.
      const bool repeated = p[k] == p[prev] || p[k] == p[next] || p[prev] == p[next];
      const bool spike = a.dot(c) > 0.0 && a.cross(c).norm() <= kSine * a.norm() * c.norm();
      if (!spike && !repeated) {
        ++k;
        continue;
      }
      // The edge prev → next is free only where both edges it replaces were, but an edge of
      // length zero has no say.
      if (p[k] == p[prev]) {
        free_edge[prev] = free_edge[k];
      } else if (p[k] != p[next]) {
        free_edge[prev] = free_edge[prev] && free_edge[k];
      }
      p.erase(p.begin() + static_cast<std::ptrdiff_t>(k));
      free_edge.erase(free_edge.begin() + static_cast<std::ptrdiff_t>(k));
      changed = true;
      if (k > 0) --k;  // the previous point may be a tip now
    }
  }
  if (p.size() < 3) p.clear(), free_edge.clear();
}

// Removes the short excursions of a shared run: where it leaves a point, runs on along the
// neighbour for a few points and comes back to within `reach` of where it left (noise carried a
// floor's loop round a column's foot a few centimetres past the silhouette and straight back;
// ShareRuns gave the column's loop the same points). Each side's region then had a lens there
// that the other side's did not match (cracks on both sides). Both sides hold the same points in
// opposite order, so both drop the same ones; a free outline keeps its notches.
void RemoveFolds(Boundary& b, double reach) {
  constexpr size_t kMaxExcursion = 8;  // points between the leaving and the returning one
  std::vector<Vector3d>& p = b.points;
  std::vector<uint8_t>& free_edge = b.free_edge;
  for (size_t i = 0; i < p.size() && p.size() > kMaxExcursion + 3;) {
    const size_t n = p.size();
    size_t back = 0;  // the furthest return: point i + back
    for (size_t m = 1; m <= kMaxExcursion + 1; ++m) {
      if (free_edge[(i + m - 1) % n]) break;
      if (m >= 2 && (p[(i + m) % n] - p[i]).norm() <= reach) back = m;
    }
    if (back == 0) {
      ++i;
      continue;
    }
    std::vector<Vector3d> points;
    std::vector<uint8_t> flags;
    for (size_t k = 0; k < n; ++k) {
      const size_t ahead = (k + n - i) % n;  // steps from i
      if (ahead > 0 && ahead < back) continue;
      points.push_back(p[k]);
      flags.push_back(ahead == 0 ? 0 : free_edge[k]);
    }
    p = std::move(points);
    free_edge = std::move(flags);
    i = std::min(i, p.size());  // the excursion may have wrapped past the end
  }
}

// One triangulated region before welding.
struct Piece {
  std::vector<Vector3d> vertices;
  std::vector<std::array<int, 3>> triangles;
  bool relaxed = false;
};

struct Loop2 {
  std::vector<Vector3d> points;  // 3D, exact
  std::vector<Vector2d> raw;     // raw chart coordinates, angle unwrapped along the loop
  int winding = 0;               // turns round a periodic chart's axis
  double mean_angle = 0, mean_height = 0;
};

Loop2 Unwrap(const Chart& chart, const Boundary& b) {
  Loop2 l;
  l.points = b.points;
  for (size_t k = 0; k < b.points.size(); ++k) {
    Vector2d r = chart.Raw(b.points[k]);
    if (chart.periodic() && k > 0) {
      r.x() += kTwoPi * std::round((l.raw.back().x() - r.x()) / kTwoPi);
    }
    l.raw.push_back(r);
  }
  if (chart.periodic() && !l.raw.empty()) {
    const double back = chart.Raw(b.points[0]).x();
    const double closing = back + kTwoPi * std::round((l.raw.back().x() - back) / kTwoPi);
    l.winding = static_cast<int>(std::round((closing - l.raw[0].x()) / kTwoPi));
  }
  for (const Vector2d& r : l.raw) l.mean_angle += r.x(), l.mean_height += r.y();
  l.mean_angle /= std::max<size_t>(1, l.raw.size());
  l.mean_height /= std::max<size_t>(1, l.raw.size());
  return l;
}

// How a torus region's loops go round the torus's axis, in `chart` (For's torus chart, whose
// second coordinate is the angle about it): how many go round, their turns summed (the two loops
// of a band turn opposite ways), and the region's middle tube angle.
struct AxisLoops {
  int round = 0;
  int turns = 0;
  double tube_angle = 0;
};

AxisLoops LoopsRoundTheAxis(const Chart& chart, const std::vector<Boundary*>& boundaries) {
  AxisLoops out;
  Vector2d tube = Vector2d::Zero();
  for (const Boundary* b : boundaries) {
    double turn = 0.0;
    for (size_t k = 0; k < b->points.size(); ++k) {
      const Vector2d r = chart.Raw(b->points[k]);
      const double next = chart.Raw(b->points[(k + 1) % b->points.size()]).y();
      turn += std::remainder(next - r.y(), kTwoPi);
      tube += Vector2d(std::cos(r.x()), std::sin(r.x()));
    }
    const int turns = static_cast<int>(std::round(turn / kTwoPi));
    out.round += turns != 0;
    out.turns += turns;
  }
  out.tube_angle = std::atan2(tube.y(), tube.x());
  return out;
}

// Undoes the boundary's self-crossings in the plane the triangulation sees (see untangle.h),
// given its unwrapped chart coordinates; returns whether it changed. An edge the untangling made
// is free only where every edge it replaced at its ends was.
bool Untangle(const Chart& chart, const std::vector<Vector2d>& raw, Boundary& b) {
  std::vector<Vector2d> plane;
  for (const Vector2d& r : raw) plane.push_back(chart.ToPlane(r));
  size_t crossings = 0;
  const std::vector<int> order = internal::UntangledOrder(plane, &crossings);
  if (crossings == 0) return false;
  const size_t n = order.size();
  Boundary out;
  out.primitive = b.primitive;
  for (size_t k = 0; k < n; ++k) {
    const size_t u = order[k], v = order[(k + 1) % n];
    out.points.push_back(b.points[u]);
    if (v == (u + 1) % n) {
      out.free_edge.push_back(b.free_edge[u]);
    } else if (u == (v + 1) % n) {
      out.free_edge.push_back(b.free_edge[v]);
    } else {
      out.free_edge.push_back(b.free_edge[u] && b.free_edge[(u + n - 1) % n] && b.free_edge[v] &&
                              b.free_edge[(v + n - 1) % n]);
    }
  }
  b = std::move(out);
  return true;
}

// Triangulates one domain and maps it back: input points keep their exact 3D positions.
absl::StatusOr<Piece> MeshDomain(const Chart& chart, const internal::Domain2& domain,
                                 const std::vector<Vector3d>& domain_3d, double angle_ref,
                                 double max_edge, const MeshOptions& options) {
  absl::StatusOr<internal::Triangulation2> t = internal::Triangulate(
      domain, max_edge, options.min_angle_degrees, options.max_vertices_per_region);
  if (!t.ok()) return t.status();
  Piece piece;
  piece.relaxed = t->size_relaxed;
  piece.vertices.resize(t->points.size());
  std::vector<uint8_t> known(t->points.size(), 0);
  for (size_t k = 0; k < domain_3d.size(); ++k) {
    const int v = t->input_vertex[k];
    if (!known[v]) piece.vertices[v] = domain_3d[k], known[v] = 1;
  }
  for (size_t v = 0; v < t->points.size(); ++v) {
    if (!known[v]) piece.vertices[v] = chart.ToSurface(chart.FromPlane(t->points[v], angle_ref));
  }
  piece.triangles = std::move(t->triangles);
  return piece;
}

struct ShapeMesher {
  const detect::Shape& shape;
  const MeshOptions& options;
  double max_edge;
  std::vector<Piece> pieces;
  std::vector<std::string> warnings;
  size_t skipped = 0;

  void Skip(std::string why) {
    ++skipped;
    warnings.push_back(std::move(why));
  }

  void AddLoop(internal::Domain2& d, std::vector<Vector3d>& d3, const Chart& chart, const Loop2& l,
               double shift) {
    std::vector<int> idx;
    for (size_t k = 0; k < l.points.size(); ++k) {
      idx.push_back(static_cast<int>(d.points.size()));
      d.points.push_back(chart.ToPlane(l.raw[k] + Vector2d(shift, 0)));
      d3.push_back(l.points[k]);
    }
    d.loops.push_back(std::move(idx));
  }

  // Untangles the boundaries in place (the free edges are read from them afterwards).
  void Run(const std::vector<Boundary*>& boundaries, int id) {
    Vector3d direction = Vector3d::UnitZ();
    if (const auto* s = std::get_if<detect::Sphere>(&shape)) {
      // The region lies left of each loop seen from outside: its loops' vector areas point into
      // it, and the projection's pole goes opposite.
      Vector3d area = Vector3d::Zero();
      for (const Boundary* b : boundaries) {
        for (size_t k = 0; k < b->points.size(); ++k) {
          area +=
              (b->points[k] - s->center).cross(b->points[(k + 1) % b->points.size()] - s->center);
        }
      }
      if (area.norm() < 1e-12 * s->radius * s->radius) {
        Skip(absl::StrCat("shape ", id, ": sphere loops enclose no side"));
        return;
      }
      direction = area.normalized();
    }
    if (const auto* t = std::get_if<detect::Torus>(&shape)) {
      Vector3d mean = Vector3d::Zero();
      size_t count = 0;
      for (const Boundary* b : boundaries) {
        for (const Vector3d& p : b->points) mean += p - t->center, ++count;
      }
      if (count > 0) direction = mean / static_cast<double>(count);
    }
    std::optional<Chart> chart = Chart::For(shape, direction);
    if (const auto* t = std::get_if<detect::Torus>(&shape); t && chart) {
      // Loops round the axis bound bands between them; an odd one out on a spindle torus closes
      // over a pole. Which one its direction tells: a loop runs with its region on the left seen
      // from outside, so round +axis (counter-clockwise seen from there) when it closes over the
      // pole on that side.
      const AxisLoops axis = LoopsRoundTheAxis(*chart, boundaries);
      std::optional<Chart> cap;
      if (axis.round % 2 == 1) cap = Chart::CapOfTorus(*t, axis.turns > 0);
      if (cap) {
        chart = cap;
      } else if (axis.round > 0) {
        chart = Chart::RoundTheAxis(*t, axis.tube_angle);
      }
    }
    if (!chart) {
      for (size_t k = 0; k < boundaries.size(); ++k) {
        Skip(absl::StrCat("shape ", id, ": ", Absl(detect::ShapeTypeName(detect::TypeOf(shape))),
                          " regions are not meshed yet"));
      }
      return;
    }
    // A loop that winds round a periodic chart's axis closes only across the seam; it is left
    // as it is.
    std::vector<Loop2> loops;
    for (Boundary* b : boundaries) {
      Loop2 l = Unwrap(*chart, *b);
      if (l.winding == 0 && Untangle(*chart, l.raw, *b)) l = Unwrap(*chart, *b);
      loops.push_back(std::move(l));
    }
    // A region closing over a pole is a sector of the development whose two seam edges meet at
    // the pole at 2π·sin α. Once that leaves the sector nearly closed round the pole (sin α above
    // a half: a flat cone, a spindle torus's dome), the polar chart instead, where the loops are
    // closed polygons round the pole, which is a vertex inside; lengths along the circles round
    // it stretch by 1 / sin α, at most 2.
    size_t round = 0;
    for (const Loop2& l : loops) round += l.winding != 0;
    if (round % 2 == 1 && chart->has_pole() && chart->pole_sine() > kPolarCapSine) {
      const Chart polar = chart->Polar();
      internal::Domain2 d;
      std::vector<Vector3d> d3;
      for (Boundary* b : boundaries) {
        Loop2 l = Unwrap(polar, *b);
        if (Untangle(polar, l.raw, *b)) l = Unwrap(polar, *b);
        AddLoop(d, d3, polar, l, 0.0);
      }
      d.points.push_back(Vector2d::Zero());
      d3.push_back(polar.ToSurface(Vector2d::Zero()));
      Emit(polar, d, d3, 0.0, id);
      return;
    }
    if (!chart->periodic()) {
      // Every loop in one domain: the parity of nesting decides what is inside.
      internal::Domain2 d;
      std::vector<Vector3d> d3;
      for (const Loop2& l : loops) AddLoop(d, d3, *chart, l, 0.0);
      Emit(*chart, d, d3, 0.0, id);
      return;
    }
    // Periodic: the angle window [θ0, θ0 + 2π) is chosen in the widest gap between the patches
    // and holes (loops that do not wind), which are shifted into it; loops that wind round the
    // axis are paired by height into bands, each cut along a seam at θ0.
    std::vector<std::pair<double, double>> spans;
    for (const Loop2& l : loops) {
      if (l.winding != 0) continue;
      double lo = l.raw[0].x(), hi = lo;
      for (const Vector2d& r : l.raw) lo = std::min(lo, r.x()), hi = std::max(hi, r.x());
      spans.push_back({lo, hi});
    }
    double theta0 = 0.0;
    if (!spans.empty()) {
      // Sample the circle; the middle of the longest run of uncovered samples.
      constexpr int kSamples = 720;
      std::vector<uint8_t> covered(kSamples, 0);
      for (const auto& [lo, hi] : spans) {
        for (int s = 0; s < kSamples; ++s) {
          const double a = kTwoPi * s / kSamples;
          const double w = a + kTwoPi * std::ceil((lo - a) / kTwoPi);  // first copy ≥ lo
          if (w <= hi) covered[s] = 1;
        }
      }
      int best = -1, best_len = 0;
      for (int s = 0; s < kSamples; ++s) {
        if (covered[s]) continue;
        int len = 0;
        while (len < kSamples && !covered[(s + len) % kSamples]) ++len;
        if (len > best_len) best_len = len, best = s;
      }
      if (best >= 0) theta0 = kTwoPi * (best + best_len / 2.0) / kSamples;
    }
    internal::Domain2 d;
    std::vector<Vector3d> d3;
    std::vector<const Loop2*> winding;
    for (const Loop2& l : loops) {
      if (l.winding == 0) {
        // Shift so that the loop starts within [θ0, θ0 + 2π).
        double lo = l.raw[0].x();
        for (const Vector2d& r : l.raw) lo = std::min(lo, r.x());
        AddLoop(d, d3, *chart, l, kTwoPi * std::ceil((theta0 - lo) / kTwoPi));
      } else if (std::abs(l.winding) == 1) {
        winding.push_back(&l);
      } else {
        Skip(absl::StrCat("shape ", id, ": a loop winds ", l.winding, " times round the axis"));
      }
    }
    std::sort(winding.begin(), winding.end(),
              [](const Loop2* a, const Loop2* b) { return a->mean_height < b->mean_height; });
    size_t first = 0;
    if (winding.size() % 2 == 1) {
      if (chart->has_pole()) {  // the loop nearest the pole closes over it
        AddCap(d, d3, *chart, *winding[0], theta0);
        first = 1;
      } else {
        Skip(absl::StrCat("shape ", id, ": a band with one loop (an open end)"));
        winding.pop_back();
      }
    }
    for (size_t w = first; w + 1 < winding.size(); w += 2) {
      AddBand(d, d3, *chart, *winding[w], *winding[w + 1], theta0);
    }
    if (d.loops.empty()) return;
    Emit(*chart, d, d3, theta0 + std::numbers::pi, id);
  }

  // The region between a loop that winds round the axis and the pole: the band between the loop
  // and the pole taken as a loop of one point (the same point at every angle), winding the other
  // way — in the development, a sector.
  void AddCap(internal::Domain2& d, std::vector<Vector3d>& d3, const Chart& chart,
              const Loop2& loop, double theta0) {
    Loop2 pole;
    pole.raw = {Vector2d(loop.raw[0].x(), 0.0)};
    pole.points = {chart.ToSurface(pole.raw[0])};
    pole.winding = -loop.winding;
    AddBand(d, d3, chart, pole, loop, theta0);
  }

  // The polygon of raw coordinates `raw` (3D `pts`), shifted into the window [θ0, θ0 + 2π) the
  // patches and holes were shifted into.
  void AddPolygon(internal::Domain2& d, std::vector<Vector3d>& d3, const Chart& chart,
                  const std::vector<Vector2d>& raw, const std::vector<Vector3d>& pts,
                  double theta0) {
    double lowest = raw[0].x();
    for (const Vector2d& r : raw) lowest = std::min(lowest, r.x());
    const double into = kTwoPi * std::round((theta0 - lowest) / kTwoPi);
    std::vector<int> idx;
    for (size_t k = 0; k < raw.size(); ++k) {
      idx.push_back(static_cast<int>(d.points.size()));
      d.points.push_back(chart.ToPlane(raw[k] + Vector2d(into, 0)));
      d3.push_back(pts[k]);
    }
    d.loops.push_back(std::move(idx));
  }

  // The band between two loops that wind round the axis as one polygon: lower loop from its
  // vertex P nearest θ0 once round to P's copy 2π on, the seam to the upper loop's vertex Q's
  // copy, the upper loop back round to Q, the seam down to P. Seam points are placed once (in
  // 3D) and shared by both copies of the seam.
  void AddBand(internal::Domain2& d, std::vector<Vector3d>& d3, const Chart& chart,
               const Loop2& lower, const Loop2& upper, double theta0) {
    auto nearest = [&](const Loop2& l, double shift) {
      size_t at = 0;
      double best = std::numeric_limits<double>::infinity();
      for (size_t k = 0; k < l.raw.size(); ++k) {
        const double a = l.raw[k].x();
        const double delta = std::abs(a + kTwoPi * std::round((shift - a) / kTwoPi) - shift);
        if (delta < best) best = delta, at = k;
      }
      return at;
    };
    size_t p = nearest(lower, theta0);
    size_t q = nearest(upper, theta0);
    const int w = lower.winding;
    const int wu = upper.winding;
    // Lower loop from P, unwrapped from P's angle on.
    std::vector<Vector2d> raw;
    std::vector<Vector3d> pts;
    const size_t nl = lower.raw.size(), nu = upper.raw.size();
    const double p_angle = lower.raw[p].x();
    for (size_t k = 0; k <= nl; ++k) {
      const size_t i = (p + k) % nl;
      double a = lower.raw[i].x() + (i < p ? kTwoPi * w : 0.0);
      if (k == nl) a = p_angle + kTwoPi * w;
      raw.push_back({a, lower.raw[i].y()});
      pts.push_back(lower.points[i]);
    }
    // Q's angle within π of P's.
    const double q_angle =
        upper.raw[q].x() + kTwoPi * std::round((p_angle - upper.raw[q].x()) / kTwoPi);
    const Vector2d pr(p_angle, lower.raw[p].y()), qr(q_angle, upper.raw[q].y());
    const double seam = (chart.ToPlane(qr) - chart.ToPlane(pr)).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(seam / max_edge)));
    std::vector<Vector2d> seam_raw;
    std::vector<Vector3d> seam_3d;
    for (int m = 1; m < pieces; ++m) {
      seam_raw.push_back(pr + (qr - pr) * (static_cast<double>(m) / pieces));
      seam_3d.push_back(chart.ToSurface(seam_raw.back()));
    }
    const Vector2d shift(kTwoPi * w, 0);
    for (size_t m = 0; m < seam_raw.size(); ++m) {
      raw.push_back(seam_raw[m] + shift);
      pts.push_back(seam_3d[m]);
    }
    // Upper loop from Q's copy, running against the lower one.
    const int dir = (wu == -w) ? 1 : -1;
    const double offset = q_angle - upper.raw[q].x();
    for (size_t k = 0; k <= nu; ++k) {
      const size_t i = (q + nu + dir * static_cast<std::ptrdiff_t>(k)) % nu;
      // Unwrapped continuously from Q's copy.
      double a;
      if (k == 0) {
        a = q_angle + kTwoPi * w;
      } else if (k == nu) {
        a = q_angle;
      } else {
        const double prev = raw.back().x();
        a = upper.raw[i].x() + offset;
        a += kTwoPi * std::round((prev - a) / kTwoPi);
      }
      raw.push_back({a, upper.raw[i].y()});
      pts.push_back(upper.points[i]);
    }
    for (size_t m = seam_raw.size(); m-- > 0;) {
      raw.push_back(seam_raw[m]);
      pts.push_back(seam_3d[m]);
    }
    AddPolygon(d, d3, chart, raw, pts, theta0);
  }

  void Emit(const Chart& chart, const internal::Domain2& d, const std::vector<Vector3d>& d3,
            double angle_ref, int id) {
    absl::StatusOr<Piece> piece = MeshDomain(chart, d, d3, angle_ref, max_edge, options);
    if (!piece.ok()) {
      Skip(absl::StrCat("shape ", id, ": ", piece.status().message()));
      return;
    }
    pieces.push_back(*std::move(piece));
  }
};

// The edge length on a shape: the flat bound, and √(8ρδ) for its smallest radius of curvature ρ
// (a cone's at the loop point nearest its apex: l·tan α at distance l from it, across the
// generators; along them it is flat).
double EdgeLength(const detect::Shape& shape, const std::vector<const optimize::Curve*>& curves,
                  double flat, double delta) {
  double rho = std::numeric_limits<double>::infinity();
  if (const auto* s = std::get_if<detect::Sphere>(&shape)) rho = s->radius;
  if (const auto* c = std::get_if<detect::Cylinder>(&shape)) rho = c->radius;
  if (const auto* t = std::get_if<detect::Torus>(&shape)) {
    rho = std::min(t->minor_radius, std::max(t->major_radius - t->minor_radius, t->minor_radius));
  }
  if (const auto* k = std::get_if<detect::Cone>(&shape)) {
    for (const optimize::Curve* c : curves) {
      for (const Vector3d& p : c->points) {
        const double l = (p - k->apex).norm();
        rho = std::min(rho, std::max(l * std::tan(k->half_angle), 1e-3 * flat));
      }
    }
  }
  return std::min(flat, std::sqrt(8.0 * rho * delta));
}

}  // namespace

absl::Status MeshOptions::Validate() const {
  if (!(min_angle_degrees > 0 && min_angle_degrees <= 30)) {
    return absl::InvalidArgumentError("min_angle_degrees must be in (0, 30]");
  }
  if (!(max_edge_fraction > 0 && max_edge_fraction <= 1)) {
    return absl::InvalidArgumentError("max_edge_fraction must be in (0, 1]");
  }
  if (!(chordal_tolerance_fraction > 0 && chordal_tolerance_fraction < 0.1)) {
    return absl::InvalidArgumentError("chordal_tolerance_fraction must be in (0, 0.1)");
  }
  if (!(curve_simplify_factor >= 0 && curve_simplify_factor <= 100)) {
    return absl::InvalidArgumentError("curve_simplify_factor must be in [0, 100]");
  }
  if (!(zip_tolerance_fraction >= 0 && zip_tolerance_fraction < 0.1)) {
    return absl::InvalidArgumentError("zip_tolerance_fraction must be in [0, 0.1)");
  }
  if (max_vertices_per_region < 100) {
    return absl::InvalidArgumentError("max_vertices_per_region must be at least 100");
  }
  return absl::OkStatus();
}

namespace internal {
void Orient(TriangleMesh& mesh, const std::vector<int>& face_region,
            const std::optional<cloud::Viewpoint>& viewpoint);
}  // namespace internal

absl::StatusOr<MeshResult> BuildMesh(const detect::Detection& detection,
                                     const optimize::OptimizedCurves& curves,
                                     const MeshOptions& options,
                                     const std::optional<cloud::Viewpoint>& viewpoint,
                                     RunContext& context) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  const int shapes = static_cast<int>(detection.primitives.size());
  Eigen::AlignedBox3d box;
  std::vector<std::vector<const optimize::Curve*>> by_shape(shapes);
  for (const optimize::Curve& c : curves.curves) {
    if (c.primitive < 0 || c.primitive >= shapes) {
      return absl::InvalidArgumentError(
          absl::StrCat("a curve names primitive ", c.primitive, " of ", shapes));
    }
    if (c.kinds.size() != c.points.size() || c.adjacent.size() != c.points.size()) {
      return absl::InvalidArgumentError("a curve's kinds or adjacency are not one per point");
    }
    for (size_t k = 0; k < c.points.size(); ++k) {
      if (!c.points[k].allFinite())
        return absl::InvalidArgumentError("a curve point is not finite");
      for (int j : c.adjacent[k]) {
        if (j < 0 || j >= shapes)
          return absl::InvalidArgumentError("a curve names a bad neighbour");
      }
      box.extend(c.points[k]);
    }
    by_shape[c.primitive].push_back(&c);
  }
  MeshResult result;
  if (box.isEmpty()) {
    result.checks = CheckMesh(result.mesh);
    return result;
  }
  const double diagonal = std::max(box.diagonal().norm(), 1e-12);
  result.chordal_tolerance = options.chordal_tolerance_fraction * diagonal;
  result.max_edge = options.max_edge_fraction * diagonal;
  std::vector<double> edge_length(shapes);
  for (int s = 0; s < shapes; ++s) {
    edge_length[s] = EdgeLength(detection.primitives[s].shape, by_shape[s], result.max_edge,
                                result.chordal_tolerance);
  }

  // Retraces and stubs among the runs no neighbour answers settled first (see unanswered.h);
  // the zip tolerance is the distance within which two open edges count as one.
  std::vector<optimize::Curve> settled = curves.curves;
  internal::SettleUnansweredRuns(settled, options.zip_tolerance_fraction * diagonal);

  // Boundaries, and the free edges among them (by exact position, welded below).
  std::vector<std::vector<Boundary>> boundaries(shapes);
  SharedRuns shared_runs;
  for (const optimize::Curve& c : settled) {
    Boundary b = Resample(c, edge_length, options.curve_simplify_factor * result.chordal_tolerance,
                          shared_runs);
    RemoveSpikes(b);
    RemoveFolds(b, result.chordal_tolerance);
    if (b.points.size() >= 3) boundaries[c.primitive].push_back(std::move(b));
  }

  // As resampled, before untangling: the curves an open edge must lie on to be free boundary.
  const std::vector<std::vector<Boundary>> resampled = boundaries;
  std::unordered_map<Vector3d, int32_t, PositionHash, PositionEqual> weld;
  std::vector<int> face_region;
  int region_id = 0;
  for (int s = 0; s < shapes; ++s) {
    if (absl::Status st = context.Check(); !st.ok()) return st;
    context.ReportProgress("mesh", static_cast<double>(s) / shapes);
    if (boundaries[s].empty()) continue;
    const detect::ShapeType type = detect::TypeOf(detection.primitives[s].shape);
    const bool wanted = (type == detect::ShapeType::kPlane && options.planes) ||
                        (type == detect::ShapeType::kSphere && options.spheres) ||
                        (type == detect::ShapeType::kCylinder && options.cylinders) ||
                        (type == detect::ShapeType::kCone && options.cones) ||
                        (type == detect::ShapeType::kTorus && options.tori);
    if (!wanted) {
      result.skipped_regions += boundaries[s].size();
      result.warnings.push_back(absl::StrCat("shape ", s, ": ", Absl(detect::ShapeTypeName(type)),
                                             " left out by the options"));
      continue;
    }
    ShapeMesher mesher{detection.primitives[s].shape, options, edge_length[s], {}, {}, 0};
    std::vector<Boundary*> list;
    for (Boundary& b : boundaries[s]) list.push_back(&b);
    mesher.Run(list, s);
    result.skipped_regions += mesher.skipped;
    for (std::string& w : mesher.warnings) result.warnings.push_back(std::move(w));
    for (Piece& piece : mesher.pieces) {
      ++result.regions;
      result.coarsened_regions += piece.relaxed;
      internal::FlipCaps(piece.vertices, piece.triangles);
      // Orient the piece along its shape's normal.
      double agree = 0;
      for (const std::array<int, 3>& t : piece.triangles) {
        const Vector3d& a = piece.vertices[t[0]];
        const Vector3d n = (piece.vertices[t[1]] - a).cross(piece.vertices[t[2]] - a);
        agree += n.dot(detect::NormalAt(detection.primitives[s].shape,
                                        (a + piece.vertices[t[1]] + piece.vertices[t[2]]) / 3.0));
      }
      std::vector<int32_t> global(piece.vertices.size());
      for (size_t v = 0; v < piece.vertices.size(); ++v) {
        auto [it, inserted] =
            weld.try_emplace(piece.vertices[v], static_cast<int32_t>(result.mesh.vertices.size()));
        if (inserted) result.mesh.vertices.push_back(piece.vertices[v]);
        global[v] = it->second;
      }
      for (const std::array<int, 3>& t : piece.triangles) {
        std::array<int32_t, 3> f = {global[t[0]], global[t[1]], global[t[2]]};
        if (agree < 0) std::swap(f[1], f[2]);
        if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
        result.mesh.faces.push_back(f);
        result.mesh.face_primitive.push_back(s);
        face_region.push_back(region_id);
      }
      ++region_id;
    }
  }
  std::vector<std::array<int32_t, 2>> free_edges;
  for (const std::vector<Boundary>& list : boundaries) {
    for (const Boundary& b : list) {
      for (size_t k = 0; k < b.points.size(); ++k) {
        if (!b.free_edge[k]) continue;
        auto a = weld.find(b.points[k]), c = weld.find(b.points[(k + 1) % b.points.size()]);
        if (a != weld.end() && c != weld.end()) {
          free_edges.push_back({std::min(a->second, c->second), std::max(a->second, c->second)});
        }
      }
    }
  }
  std::sort(free_edges.begin(), free_edges.end());
  result.removed_faces += internal::RemoveDoubledFaces(result.mesh, face_region);
  const internal::ZipStats zip = internal::ZipCracks(result.mesh, face_region, free_edges,
                                                     options.zip_tolerance_fraction * diagonal);
  result.zipped_vertices = zip.merged_vertices;
  result.split_edges = zip.split_edges;
  // Zipping can close a flap in turn.
  result.removed_faces += internal::RemoveDoubledFaces(result.mesh, face_region);
  result.non_manifold_removed = internal::RemoveNonManifoldFaces(result.mesh, face_region);
  // Open edges along a curve with nothing alongside to stitch them to are the free boundary; an
  // open edge off the curves as resampled (a hole the triangulation or the untangling left)
  // stays a crack. Without zipping nothing is stitched, so nothing is told apart either.
  const std::vector<std::array<int32_t, 3>> unmatched =
      options.zip_tolerance_fraction > 0
          ? internal::UnmatchedOpenEdges(result.mesh, face_region, free_edges,
                                         options.zip_tolerance_fraction * diagonal)
          : std::vector<std::array<int32_t, 3>>{};
  for (const auto& [a, b, face] : unmatched) {
    const int shape = result.mesh.face_primitive[face];
    const Vector3d mid = 0.5 * (result.mesh.vertices[a] + result.mesh.vertices[b]);
    double nearest = std::numeric_limits<double>::infinity();
    for (const Boundary& bd : resampled[shape]) {
      for (size_t k = 0; k < bd.points.size(); ++k) {
        nearest = std::min(
            nearest, SegmentDistance(mid, bd.points[k], bd.points[(k + 1) % bd.points.size()]));
      }
    }
    if (nearest <= result.chordal_tolerance) free_edges.push_back({a, b});
  }
  std::sort(free_edges.begin(), free_edges.end());
  internal::CompactVertices(result.mesh, free_edges);
  internal::Orient(result.mesh, face_region, viewpoint);
  const internal::SeparateStats separated = internal::SeparateFans(result.mesh, free_edges);
  result.cut_edges = separated.cut_edges;
  result.split_vertices = separated.split_vertices;
  result.checks = CheckMesh(result.mesh, &free_edges);
  context.ReportProgress("mesh", 1.0);
  return result;
}

}  // namespace primesh::mesh
