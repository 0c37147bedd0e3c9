#include "shared_runs.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "problem.h"

namespace primesh::optimize::internal {
namespace {

// Unanswered runs up to this many points next to a corner are dropped.
constexpr size_t kMaxStub = 3;

// Consecutive intersection points of one curve along one neighbouring shape.
struct Run {
  size_t curve = 0;
  size_t begin = 0;    // index of the first point
  size_t length = 0;   // points, wrapping round the loop's end
  bool whole = false;  // the whole loop (it has no other points)
  int neighbour = -1;
};

// The neighbour along which point k of `c` runs, or −1.
int RunNeighbour(const Curve& c, size_t k) {
  return c.kinds[k] == PointKind::kIntersection && c.adjacent[k].size() == 1 ? c.adjacent[k][0]
                                                                             : -1;
}

std::vector<Run> RunsOf(const Curve& c, size_t curve) {
  const size_t n = c.points.size();
  std::vector<int> along(n);
  for (size_t k = 0; k < n; ++k) along[k] = RunNeighbour(c, k);
  // A gap of up to kMaxStub regular points between two stretches along the same neighbour (a
  // stray boundary point off the edge) is part of one run: split in two, both halves would pair
  // with the neighbour's one run and take its whole length each. A corner is kept.
  auto regular = [&](size_t k) { return c.kinds[k % n] == PointKind::kRegular; };
  for (size_t k = 0; k < n; ++k) {
    if (along[k] < 0 || !regular(k + 1)) continue;
    size_t gap = 1;
    while (gap <= kMaxStub && gap < n && regular(k + 1 + gap)) ++gap;
    if (gap > kMaxStub || along[(k + 1 + gap) % n] != along[k]) continue;
    for (size_t g = 1; g <= gap; ++g) along[(k + g) % n] = along[k];
  }
  std::vector<Run> runs;
  // Start after a break: a point in no run, or whose neighbour differs from its predecessor's.
  size_t start = n;
  for (size_t k = 0; k < n && start == n; ++k) {
    const int previous = along[(k + n - 1) % n];
    if (along[k] < 0 || previous < 0 || along[k] != previous) start = k;
  }
  if (start == n) {
    if (n > 0 && along[0] >= 0) runs.push_back({curve, 0, n, true, along[0]});
    return runs;
  }
  for (size_t step = 0; step < n;) {
    const size_t k = (start + step) % n;
    if (along[k] < 0) {
      ++step;
      continue;
    }
    Run r{curve, k, 0, false, along[k]};
    while (step < n && along[(start + step) % n] == r.neighbour) ++r.length, ++step;
    runs.push_back(r);
  }
  return runs;
}

std::vector<Eigen::Vector3d> PointsOf(const std::vector<Curve>& curves, const Run& r) {
  const Curve& c = curves[r.curve];
  std::vector<Eigen::Vector3d> p;
  for (size_t s = 0; s < r.length; ++s) p.push_back(c.points[(r.begin + s) % c.points.size()]);
  return p;
}

// Mean distance from a's points to their nearest in b.
double MeanGap(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double sum = 0.0;
  for (const Eigen::Vector3d& p : a) {
    double best = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& q : b) best = std::min(best, (p - q).squaredNorm());
    sum += std::sqrt(best);
  }
  return sum / static_cast<double>(a.size());
}

// The position of p along the polyline `line` (closed when `closed`): segment index plus the
// fraction along it, of the segment nearest to p; beyond an open end it extrapolates.
double ParameterAlong(const std::vector<Eigen::Vector3d>& line, bool closed,
                      const Eigen::Vector3d& p) {
  const size_t segments = closed ? line.size() : line.size() - 1;
  double best = std::numeric_limits<double>::infinity(), parameter = 0.0;
  for (size_t s = 0; s < segments; ++s) {
    const Eigen::Vector3d& a = line[s];
    const Eigen::Vector3d d = line[(s + 1) % line.size()] - a;
    double t = (p - a).dot(d) / std::max(d.squaredNorm(), 1e-300);
    const bool first = !closed && s == 0, last = !closed && s + 1 == segments;
    const double clamped = std::clamp(t, first ? -1e9 : 0.0, last ? 1e9 : 1.0);
    const double distance = (a + clamped * d - p).squaredNorm();
    if (distance < best) best = distance, parameter = static_cast<double>(s) + clamped;
  }
  return parameter;
}

// The two runs' points in one sequence along `r`'s direction, on both shapes, each with its
// parameter along r (ParameterAlong).
struct Merged {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> parameter;
  bool reversed = false;  // s runs the other way
  // The stretch of r that s spans: from s's first point's parameter on by `span` (signed; in r's
  // segments, so a whole turn of a closed r is ±r.size()).
  double first = 0.0, span = 0.0;
};

Merged Merge(const std::vector<Eigen::Vector3d>& r, const std::vector<Eigen::Vector3d>& s,
             bool closed, const detect::Shape& a, const detect::Shape& b, double reach) {
  Merged out;
  std::vector<std::pair<double, Eigen::Vector3d>> all;
  for (size_t k = 0; k < r.size(); ++k) all.push_back({static_cast<double>(k), r[k]});
  double previous = 0.0;
  for (size_t k = 0; k < s.size(); ++k) {
    const double t = ParameterAlong(r, closed, s[k]);
    if (k == 0) {
      out.first = t;
    } else {
      double step = t - previous;
      if (closed && step > 0.5 * r.size()) step -= r.size();
      if (closed && step < -0.5 * r.size()) step += r.size();
      out.span += step;
    }
    previous = t;
    all.push_back({t, s[k]});
  }
  out.reversed = out.span < 0.0;
  std::stable_sort(all.begin(), all.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  // One point where the two sides had nearly the same one.
  const double tiny = 0.05 * reach;
  const std::vector<const detect::Shape*> shapes = {&a, &b};
  for (const auto& [t, p] : all) {
    Eigen::Vector3d q = ProjectOntoAll(shapes, p);
    if ((q - p).norm() > reach) q = p;
    if (!out.points.empty() && (out.points.back() - q).norm() < tiny) continue;
    out.points.push_back(q);
    out.parameter.push_back(t);
  }
  if (closed && out.points.size() > 1 && (out.points.back() - out.points.front()).norm() < tiny) {
    out.points.pop_back();
    out.parameter.pop_back();
  }
  return out;
}

// The merged points for s's side, in s's direction: all of them, or where r is a whole loop and s
// is not, those on the stretch s spans (else s's side would take the whole loop in its place,
// and go round it and on over its own other points).
std::vector<Eigen::Vector3d> FollowerSide(const Merged& m, bool r_whole, bool s_whole,
                                          size_t r_size) {
  std::vector<Eigen::Vector3d> side;
  if (!r_whole || s_whole) {
    side = m.points;
  } else {
    // In r's direction from the stretch's start, across r's seam.
    const double n = static_cast<double>(r_size);
    const double from = m.span < 0.0 ? m.first + m.span : m.first, length = std::abs(m.span);
    std::vector<std::pair<double, size_t>> on;
    for (size_t k = 0; k < m.points.size(); ++k) {
      const double along = std::fmod(m.parameter[k] - from + 2.0 * n, n);
      if (along <= length) on.push_back({along, k});
    }
    std::sort(on.begin(), on.end());
    for (const auto& [along, k] : on) side.push_back(m.points[k]);
  }
  if (m.reversed) std::reverse(side.begin(), side.end());
  return side;
}

struct Edit {
  size_t begin, length;
  bool whole;
  std::vector<Eigen::Vector3d> points;
  int neighbour;
};

// Applies non-overlapping run replacements to one curve.
void Apply(Curve& c, std::vector<Edit> edits) {
  const size_t n = c.points.size();
  std::vector<int> owner(n, -1);
  for (size_t e = 0; e < edits.size(); ++e) {
    for (size_t s = 0; s < edits[e].length; ++s)
      owner[(edits[e].begin + s) % n] = static_cast<int>(e);
  }
  Curve out;
  out.primitive = c.primitive;
  out.outer = c.outer;
  auto put = [&](const Eigen::Vector3d& p, PointKind kind, const std::vector<int>& adjacent) {
    out.points.push_back(p);
    out.kinds.push_back(kind);
    out.adjacent.push_back(adjacent);
  };
  // Start at a point that no edit owns, or, where the edits cover the whole loop (a whole-loop
  // edit, or runs along two neighbours that meet end to end), at the first point of one.
  size_t start = 0;
  while (start < n && owner[start] >= 0) ++start;
  if (start == n) start = edits[0].begin;
  for (size_t step = 0; step < n; ++step) {
    const size_t k = (start + step) % n;
    if (owner[k] < 0) {
      put(c.points[k], c.kinds[k], c.adjacent[k]);
      continue;
    }
    const Edit& e = edits[owner[k]];
    if (k != e.begin) continue;  // the edit is written at its first point
    for (const Eigen::Vector3d& p : e.points) put(p, PointKind::kIntersection, {e.neighbour});
  }
  c = std::move(out);
}

}  // namespace

size_t ShareRuns(std::vector<Curve>& curves, const detect::Detection& detection, double reach) {
  std::vector<Run> runs;
  for (size_t c = 0; c < curves.size(); ++c) {
    for (const Run& r : RunsOf(curves[c], c)) runs.push_back(r);
  }
  std::vector<std::vector<Eigen::Vector3d>> points(runs.size());
  for (size_t r = 0; r < runs.size(); ++r) points[r] = PointsOf(curves, runs[r]);
  // Each run's best partner: a run of the neighbour along this run's shape, nearest on average.
  std::vector<size_t> partner(runs.size(), SIZE_MAX);
  for (size_t r = 0; r < runs.size(); ++r) {
    double best = reach;
    for (size_t s = 0; s < runs.size(); ++s) {
      if (curves[runs[s].curve].primitive != runs[r].neighbour ||
          runs[s].neighbour != curves[runs[r].curve].primitive) {
        continue;
      }
      const double gap = MeanGap(points[r], points[s]);
      if (gap < best) best = gap, partner[r] = s;
    }
  }
  std::vector<std::vector<Edit>> edits(curves.size());
  size_t shared = 0;
  for (size_t r = 0; r < runs.size(); ++r) {
    const size_t s = partner[r];
    if (s == SIZE_MAX || s < r || partner[s] != r) continue;  // each mutual pair once
    // The longer run gives the direction and the parameter.
    const bool swap = points[s].size() > points[r].size();
    const size_t lead = swap ? s : r, follow = swap ? r : s;
    if (points[lead].size() < 2) continue;
    const Run& a = runs[lead];
    const Run& b = runs[follow];
    const Merged merged = Merge(points[lead], points[follow], a.whole,
                                detection.primitives[curves[a.curve].primitive].shape,
                                detection.primitives[curves[b.curve].primitive].shape, reach);
    std::vector<Eigen::Vector3d> other =
        FollowerSide(merged, a.whole, b.whole, points[lead].size());
    shared += merged.points.size() + other.size();
    edits[a.curve].push_back({a.begin, a.length, a.whole, merged.points, a.neighbour});
    edits[b.curve].push_back({b.begin, b.length, b.whole, std::move(other), b.neighbour});
  }
  // A stub of a run or two that the neighbour's curve does not answer lies at a corner, where
  // the labels of a third shape's edge reached round it: the corner stands for it.
  std::vector<uint8_t> paired(runs.size(), 0);
  for (size_t r = 0; r < runs.size(); ++r) {
    if (partner[r] != SIZE_MAX && partner[partner[r]] == r) paired[r] = paired[partner[r]] = 1;
  }
  for (size_t r = 0; r < runs.size(); ++r) {
    const Run& run = runs[r];
    if (paired[r] || run.whole || run.length > kMaxStub) continue;
    const Curve& c = curves[run.curve];
    const size_t n = c.points.size();
    const size_t before = (run.begin + n - 1) % n, after = (run.begin + run.length) % n;
    if (c.kinds[before] == PointKind::kCorner || c.kinds[after] == PointKind::kCorner) {
      edits[run.curve].push_back({run.begin, run.length, false, {}, run.neighbour});
    }
  }
  for (size_t c = 0; c < curves.size(); ++c) {
    if (!edits[c].empty()) Apply(curves[c], std::move(edits[c]));
  }
  return shared;
}

}  // namespace primesh::optimize::internal
