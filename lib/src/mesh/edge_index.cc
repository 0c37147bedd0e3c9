// The faces round each undirected edge (see edge_index.h).
#include "edge_index.h"

#include <algorithm>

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

}  // namespace primesh::mesh::internal
