#include "orientation.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace primesh::estimate::internal {
namespace {

constexpr uint32_t kNone = std::numeric_limits<uint32_t>::max();

// The symmetric closure of the directed graph, in compressed rows.
struct Adjacency {
  std::vector<uint32_t> offsets;
  std::vector<uint32_t> targets;
};

Adjacency Symmetrize(size_t n, std::span<const uint32_t> graph, size_t degree,
                     std::span<const uint8_t> skip) {
  Adjacency a;
  a.offsets.assign(n + 1, 0);
  auto valid = [&](size_t i, uint32_t j) { return j != kNone && j != i && !skip[i] && !skip[j]; };
  for (size_t i = 0; i < n; ++i) {
    for (size_t e = 0; e < degree; ++e) {
      const uint32_t j = graph[i * degree + e];
      if (!valid(i, j)) continue;
      ++a.offsets[i + 1];
      ++a.offsets[j + 1];
    }
  }
  for (size_t i = 0; i < n; ++i) a.offsets[i + 1] += a.offsets[i];
  a.targets.resize(a.offsets[n]);
  std::vector<uint32_t> fill(a.offsets.begin(), a.offsets.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    for (size_t e = 0; e < degree; ++e) {
      const uint32_t j = graph[i * degree + e];
      if (!valid(i, j)) continue;
      a.targets[fill[i]++] = j;
      a.targets[fill[j]++] = static_cast<uint32_t>(i);
    }
  }
  return a;
}

}  // namespace

void OrientTowards(std::span<const Eigen::Vector3f> points, const Eigen::Vector3d& viewpoint,
                   std::span<Eigen::Vector3f> normals) {
  for (size_t i = 0; i < points.size(); ++i) {
    if ((viewpoint - points[i].cast<double>()).dot(normals[i].cast<double>()) < 0.0) {
      normals[i] = -normals[i];
    }
  }
}

size_t OrientByPropagation(std::span<const Eigen::Vector3f> points, std::span<const uint32_t> graph,
                           size_t degree, std::span<const uint8_t> skip,
                           std::span<Eigen::Vector3f> normals) {
  const size_t n = points.size();
  const Adjacency adj = Symmetrize(n, graph, degree, skip);

  // Connected parts, each listed once, by breadth-first search in index order.
  std::vector<uint32_t> part(n, kNone);
  std::vector<uint32_t> order;
  order.reserve(n);
  std::vector<uint32_t> part_begin;
  for (size_t s = 0; s < n; ++s) {
    if (skip[s] || part[s] != kNone) continue;
    const uint32_t id = static_cast<uint32_t>(part_begin.size());
    part_begin.push_back(static_cast<uint32_t>(order.size()));
    part[s] = id;
    order.push_back(static_cast<uint32_t>(s));
    for (size_t head = part_begin.back(); head < order.size(); ++head) {
      const uint32_t i = order[head];
      for (uint32_t e = adj.offsets[i]; e < adj.offsets[i + 1]; ++e) {
        const uint32_t j = adj.targets[e];
        if (part[j] == kNone) {
          part[j] = id;
          order.push_back(j);
        }
      }
    }
  }
  part_begin.push_back(static_cast<uint32_t>(order.size()));

  // A bucket queue on the quantised weight |n_i · n_j| stands in for a binary heap: the spanning
  // tree differs only among edges whose weights agree to 1/kBuckets, and pushing and popping
  // become O(1), which makes this sequential pass cheap next to the parallel ones.
  constexpr int kBuckets = 64;
  struct Edge {
    uint32_t to;
    uint32_t from;
  };
  std::vector<std::vector<Edge>> buckets(kBuckets);
  // The best bucket each point is queued in: a point is queued again only through a better edge
  // (Prim's decrease-key), which keeps the queue near the size of the front.
  std::vector<int8_t> queued(n, -1);
  int top = -1;
  auto push = [&](float weight, uint32_t to, uint32_t from) {
    const int b = std::min(kBuckets - 1, static_cast<int>(weight * kBuckets));
    if (b <= queued[to]) return;
    queued[to] = static_cast<int8_t>(b);
    buckets[b].push_back({to, from});
    top = std::max(top, b);
  };
  std::vector<uint8_t> done(n, 0);
  const size_t parts = part_begin.size() - 1;
  for (size_t p = 0; p < parts; ++p) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    uint32_t seed = order[part_begin[p]];
    for (uint32_t k = part_begin[p]; k < part_begin[p + 1]; ++k) {
      const uint32_t i = order[k];
      centroid += points[i].cast<double>();
      if (points[i].z() > points[seed].z() || (points[i].z() == points[seed].z() && i < seed)) {
        seed = i;
      }
    }
    centroid /= static_cast<double>(part_begin[p + 1] - part_begin[p]);
    Eigen::Vector3d away = points[seed].cast<double>() - centroid;
    if (away.squaredNorm() == 0.0) away = Eigen::Vector3d::UnitZ();
    if (away.dot(normals[seed].cast<double>()) < 0.0) normals[seed] = -normals[seed];

    push(1.0f, seed, seed);
    while (top >= 0) {
      const Edge edge = buckets[top].back();
      buckets[top].pop_back();
      while (top >= 0 && buckets[top].empty()) --top;
      if (done[edge.to]) continue;
      done[edge.to] = 1;
      if (edge.from != edge.to && normals[edge.from].dot(normals[edge.to]) < 0.0f) {
        normals[edge.to] = -normals[edge.to];
      }
      const uint32_t i = edge.to;
      for (uint32_t e = adj.offsets[i]; e < adj.offsets[i + 1]; ++e) {
        const uint32_t j = adj.targets[e];
        if (!done[j]) push(std::abs(normals[i].dot(normals[j])), j, i);
      }
    }
  }
  return parts;
}

}  // namespace primesh::estimate::internal
