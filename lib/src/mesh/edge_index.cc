// The faces round each undirected edge (see edge_index.h).
#include "edge_index.h"

#include <algorithm>
#include <numeric>

namespace primesh::mesh::internal {

EdgeIndex::EdgeIndex(const std::vector<std::array<int32_t, 3>>& faces) {
  uses_.reserve(faces.size() * 2);
  for (size_t f = 0; f < faces.size(); ++f) Add(faces[f], static_cast<int>(f));
}

int64_t EdgeIndex::Key(int32_t a, int32_t b) {
  return (static_cast<int64_t>(std::min(a, b)) << 32) | static_cast<uint32_t>(std::max(a, b));
}

void EdgeIndex::Add(const std::array<int32_t, 3>& t, int f) {
  for (int i = 0; i < 3; ++i) uses_[Key(t[i], t[(i + 1) % 3])].push_back({f, i});
}

void EdgeIndex::Remove(const std::array<int32_t, 3>& t, int f) {
  for (int i = 0; i < 3; ++i) {
    auto it = uses_.find(Key(t[i], t[(i + 1) % 3]));
    if (it == uses_.end()) continue;
    std::vector<EdgeUse>& list = it->second;
    list.erase(
        std::remove_if(list.begin(), list.end(), [f](const EdgeUse& u) { return u.face == f; }),
        list.end());
  }
}

const std::vector<EdgeUse>& EdgeIndex::Uses(int32_t a, int32_t b) const {
  static const std::vector<EdgeUse> kNone;
  auto it = uses_.find(Key(a, b));
  return it == uses_.end() ? kNone : it->second;
}

std::vector<std::pair<int32_t, int32_t>> EdgeIndex::SortedEdges() const {
  std::vector<std::pair<int32_t, int32_t>> edges;
  edges.reserve(uses_.size());
  for (const auto& [key, uses] : uses_) {
    if (!uses.empty()) {
      edges.push_back({static_cast<int32_t>(key >> 32), static_cast<int32_t>(key & 0xffffffff)});
    }
  }
  std::sort(edges.begin(), edges.end());
  return edges;
}

int FindRoot(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

std::vector<std::vector<std::pair<int, int>>> VertexFans(
    const std::vector<std::array<int32_t, 3>>& faces, size_t vertex_count,
    const std::set<std::array<int32_t, 2>>* cut) {
  std::vector<std::vector<int>> around(vertex_count);
  for (size_t f = 0; f < faces.size(); ++f) {
    for (int32_t v : faces[f]) around[v].push_back(static_cast<int>(f));
  }
  std::vector<std::vector<std::pair<int, int>>> fans(vertex_count);
  for (size_t v = 0; v < vertex_count; ++v) {
    const std::vector<int>& fs = around[v];
    std::vector<int> parent(fs.size());
    std::iota(parent.begin(), parent.end(), 0);
    const int32_t u = static_cast<int32_t>(v);
    std::unordered_map<int32_t, int> seen;  // other vertex → first local face on the edge to it
    for (size_t k = 0; k < fs.size(); ++k) {
      for (int32_t w : faces[fs[k]]) {
        if (w == u || (cut && cut->count({std::min(u, w), std::max(u, w)}))) continue;
        auto [it, inserted] = seen.try_emplace(w, static_cast<int>(k));
        if (!inserted) parent[FindRoot(parent, static_cast<int>(k))] = FindRoot(parent, it->second);
      }
    }
    std::unordered_map<int, int> fan_of_root;
    for (size_t k = 0; k < fs.size(); ++k) {
      const int root = FindRoot(parent, static_cast<int>(k));
      const int fan =
          fan_of_root.try_emplace(root, static_cast<int>(fan_of_root.size())).first->second;
      fans[v].push_back({fs[k], fan});
    }
  }
  return fans;
}

}  // namespace primesh::mesh::internal
