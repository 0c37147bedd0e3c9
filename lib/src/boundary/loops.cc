#include "loops.h"

#include <algorithm>

#include "primesh/cloud/kd_tree.h"

namespace primesh::boundary::internal {
namespace {

// Flooding visits at most this many nodes per candidate, so that a tangle of noise candidates
// cannot make the search exponential.
constexpr size_t kVisitsPerNode = 16;

std::vector<Eigen::Vector3f> Positions(const std::vector<Candidate>& candidates) {
  std::vector<Eigen::Vector3f> p(candidates.size());
  for (size_t i = 0; i < p.size(); ++i) p[i] = candidates[i].position.cast<float>();
  return p;
}

// The longest loop from `seed` back to it through nodes not yet `removed`, or empty.
std::vector<uint32_t> LongestLoopFrom(uint32_t seed, const std::vector<std::vector<uint32_t>>& next,
                                      const std::vector<uint8_t>& removed) {
  const size_t n = next.size();
  std::vector<int32_t> depth(n, -1);
  std::vector<uint8_t> on_path(n, 0);
  struct Frame {
    uint32_t node;
    size_t edge;
  };
  std::vector<Frame> stack = {{seed, 0}};
  depth[seed] = 0;
  on_path[seed] = 1;
  std::vector<uint32_t> best;
  size_t visits = 0;
  const size_t budget = kVisitsPerNode * n;
  std::vector<uint32_t> path = {seed};
  while (!stack.empty() && visits < budget) {
    Frame& top = stack.back();
    if (top.edge >= next[top.node].size()) {
      on_path[top.node] = 0;
      stack.pop_back();
      path.pop_back();
      continue;
    }
    const uint32_t w = next[top.node][top.edge++];
    if (removed[w]) continue;
    const int32_t d = depth[top.node] + 1;
    if (w == seed) {
      if (path.size() > best.size()) best = path;
      continue;
    }
    // Reaching a point a second time: go on only along the longer path.
    if (on_path[w] || (depth[w] >= 0 && depth[w] >= d)) continue;
    depth[w] = d;
    on_path[w] = 1;
    path.push_back(w);
    stack.push_back({w, 0});
    ++visits;
  }
  return best;
}

}  // namespace

std::vector<std::vector<uint32_t>> LinkCandidates(const std::vector<Candidate>& candidates,
                                                  const BoundaryOptions& options) {
  const std::vector<Eigen::Vector3f> p = Positions(candidates);
  const cloud::KdTree tree(p);
  std::vector<std::vector<uint32_t>> next(candidates.size());
  std::vector<cloud::Neighbor> near;
  for (uint32_t c = 0; c < candidates.size(); ++c) {
    const Candidate& a = candidates[c];
    tree.Radius(p[c], static_cast<float>(options.link_radius_factor * a.radius), near);
    for (const cloud::Neighbor& nb : near) {  // sorted by distance
      if (nb.index == c) continue;
      const Candidate& b = candidates[nb.index];
      if ((b.position - a.position).dot(a.tangent) <= 0.0 || b.tangent.dot(a.tangent) <= 0.0) {
        continue;
      }
      next[c].push_back(nb.index);
      if (static_cast<int>(next[c].size()) == options.graph_neighbors) break;
    }
  }
  return next;
}

std::vector<std::vector<uint32_t>> TraceLoops(const std::vector<Candidate>& candidates,
                                              const std::vector<std::vector<uint32_t>>& next,
                                              const BoundaryOptions& options, RandomStream& rng) {
  std::vector<std::vector<uint32_t>> loops;
  const size_t n = candidates.size();
  if (n == 0) return loops;
  const std::vector<Eigen::Vector3f> p = Positions(candidates);
  const cloud::KdTree tree(p);
  std::vector<uint8_t> removed(n, 0);
  std::vector<cloud::Neighbor> near;
  while (true) {
    std::vector<uint32_t> alive;
    for (uint32_t c = 0; c < n; ++c) {
      if (!removed[c] && !next[c].empty()) alive.push_back(c);
    }
    if (alive.empty()) break;
    std::vector<uint32_t> best;
    for (int s = 0; s < options.loop_seeds; ++s) {
      const uint32_t seed = alive[rng.UniformIndex(alive.size())];
      std::vector<uint32_t> loop = LongestLoopFrom(seed, next, removed);
      if (loop.size() > best.size()) best = std::move(loop);
    }
    if (best.empty()) break;
    for (uint32_t c : best) {
      removed[c] = 1;
      tree.Radius(p[c], candidates[c].radius, near, cloud::NeighborOrder::kAny);
      for (const cloud::Neighbor& nb : near) removed[nb.index] = 1;
    }
    if (static_cast<int>(best.size()) >= options.min_loop_points) loops.push_back(std::move(best));
  }
  return loops;
}

}  // namespace primesh::boundary::internal
