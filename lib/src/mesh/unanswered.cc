// Retraces dropped and stubs freed among the runs no neighbour answers (see unanswered.h).
#include "unanswered.h"

#include <algorithm>
#include <limits>
#include <set>
#include <tuple>

namespace primesh::mesh::internal {
namespace {

using Eigen::Vector3d;
using optimize::PointKind;

// A maximal run of one curve's intersection points on one neighbour.
struct Run {
  size_t curve = 0, begin = 0, length = 0;  // points begin … begin + length − 1, cyclic
  int neighbour = -1;
  bool answered = false;
};

bool InRun(const optimize::Curve& c, size_t k) {
  return c.kinds[k] == PointKind::kIntersection && c.adjacent[k].size() == 1;
}

std::vector<Run> RunsOf(const optimize::Curve& c, size_t curve) {
  std::vector<Run> runs;
  const size_t n = c.points.size();
  size_t start = n;  // a point that starts a run or is in none
  for (size_t k = 0; k < n && start == n; ++k) {
    const size_t previous = (k + n - 1) % n;
    if (!InRun(c, k) || !InRun(c, previous) || c.adjacent[k] != c.adjacent[previous]) start = k;
  }
  if (start == n) return runs;  // a whole loop on one neighbour (or none): nothing to settle
  for (size_t step = 0; step < n;) {
    const size_t k = (start + step) % n;
    if (!InRun(c, k)) {
      ++step;
      continue;
    }
    Run r{curve, k, 0, c.adjacent[k][0], false};
    while (step < n && InRun(c, (start + step) % n) &&
           c.adjacent[(start + step) % n][0] == r.neighbour) {
      ++r.length, ++step;
    }
    runs.push_back(r);
  }
  return runs;
}

double SegmentDistance(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
  return (p - a - t * ab).norm();
}

}  // namespace

UnansweredStats SettleUnansweredRuns(std::vector<optimize::Curve>& curves, double tolerance,
                                     size_t max_stub) {
  UnansweredStats stats;
  // (shape, neighbour, position) for every point a shape's curves hold on a neighbour.
  std::set<std::tuple<int, int, double, double, double>> held;
  for (const optimize::Curve& c : curves) {
    for (size_t k = 0; k < c.points.size(); ++k) {
      if (c.kinds[k] == PointKind::kRegular) continue;
      for (int j : c.adjacent[k]) {
        held.insert({c.primitive, j, c.points[k].x(), c.points[k].y(), c.points[k].z()});
      }
    }
  }
  std::vector<Run> runs;
  for (size_t c = 0; c < curves.size(); ++c) {
    for (Run r : RunsOf(curves[c], c)) {
      const optimize::Curve& curve = curves[c];
      size_t answered = 0;
      for (size_t s = 0; s < r.length; ++s) {
        const Vector3d& p = curve.points[(r.begin + s) % curve.points.size()];
        answered += held.count({r.neighbour, curve.primitive, p.x(), p.y(), p.z()});
      }
      r.answered = 2 * answered >= r.length;
      runs.push_back(r);
    }
  }
  // Per curve: points to drop, and points to free.
  std::vector<std::vector<uint8_t>> drop(curves.size()), freed(curves.size());
  for (size_t c = 0; c < curves.size(); ++c) {
    drop[c].assign(curves[c].points.size(), 0);
    freed[c].assign(curves[c].points.size(), 0);
  }
  for (const Run& r : runs) {
    if (r.answered) continue;
    const optimize::Curve& curve = curves[r.curve];
    const size_t n = curve.points.size();
    // The mean distance of the run's points to the nearest answered run of the same shape along
    // the same neighbour.
    double best = std::numeric_limits<double>::infinity();
    for (const Run& t : runs) {
      if (!t.answered || t.neighbour != r.neighbour ||
          curves[t.curve].primitive != curve.primitive || t.length < 2) {
        continue;
      }
      const optimize::Curve& other = curves[t.curve];
      const size_t m = other.points.size();
      double sum = 0.0;
      for (size_t s = 0; s < r.length && sum < best * r.length; ++s) {
        const Vector3d& p = curve.points[(r.begin + s) % n];
        double d = std::numeric_limits<double>::infinity();
        for (size_t u = 0; u + 1 < t.length; ++u) {
          d = std::min(d, SegmentDistance(p, other.points[(t.begin + u) % m],
                                          other.points[(t.begin + u + 1) % m]));
        }
        sum += d;
      }
      best = std::min(best, sum / static_cast<double>(r.length));
    }
    std::vector<uint8_t>& mark = best <= tolerance ? drop[r.curve] : freed[r.curve];
    if (best > tolerance && r.length > max_stub) continue;
    for (size_t s = 0; s < r.length; ++s) mark[(r.begin + s) % n] = 1;
    ++(best <= tolerance ? stats.retraces : stats.stubs);
  }
  // Dents: a few free points between two answered runs on the same neighbour, where noise took
  // the loop a few centimetres off the edge and back (a pipe's loop at a reducer's rim, and the
  // reducer's, each dented on its own side: a hole in the mesh, crossed by the triangulation).
  // Dropped, the loop runs straight from one run's end to the next run's start, both on the
  // neighbour, whose curve holds them too.
  for (size_t a = 0; a < runs.size(); ++a) {
    const Run& r = runs[a];
    size_t b = a + 1;
    if (b == runs.size() || runs[b].curve != r.curve) {
      b = a;  // the curve's first run follows its last
      while (b > 0 && runs[b - 1].curve == r.curve) --b;
    }
    const Run& t = runs[b];
    if (b == a || !r.answered || !t.answered || t.neighbour != r.neighbour) continue;
    const optimize::Curve& curve = curves[r.curve];
    const size_t n = curve.points.size();
    const size_t first = (r.begin + r.length) % n;
    const size_t gap = (t.begin + n - first) % n;
    if (gap == 0 || gap > max_stub) continue;
    // Within `tolerance` of the straight line across (the rest of a loop between the two ends of
    // one run can be as few points, far off).
    const Vector3d& from = curve.points[(first + n - 1) % n];
    const Vector3d& to = curve.points[t.begin];
    bool dent = true;
    for (size_t s = 0; s < gap; ++s) {
      const size_t k = (first + s) % n;
      dent &= curve.kinds[k] == PointKind::kRegular && !drop[r.curve][k] &&
              SegmentDistance(curve.points[k], from, to) <= tolerance;
    }
    if (!dent) continue;
    for (size_t s = 0; s < gap; ++s) drop[r.curve][(first + s) % n] = 1;
    ++stats.dents;
  }
  for (size_t c = 0; c < curves.size(); ++c) {
    optimize::Curve& curve = curves[c];
    optimize::Curve out{curve.primitive, curve.outer, {}, {}, {}};
    for (size_t k = 0; k < curve.points.size(); ++k) {
      if (drop[c][k]) continue;
      out.points.push_back(curve.points[k]);
      out.kinds.push_back(freed[c][k] ? PointKind::kRegular : curve.kinds[k]);
      out.adjacent.push_back(freed[c][k] ? std::vector<int>{} : curve.adjacent[k]);
    }
    curve = std::move(out);
  }
  return stats;
}

}  // namespace primesh::mesh::internal
