// Internal to mesh: the faces round each undirected edge of a triangle mesh, the one index that
// the repairs (zipping, the removal of third faces), the orientation and the checks all work
// from; it follows edits face by face, as zipping needs.
#ifndef PRIMESH_SRC_MESH_EDGE_INDEX_H_
#define PRIMESH_SRC_MESH_EDGE_INDEX_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <set>
#include <unordered_map>
#include <utility>
#include <vector>

namespace primesh::mesh::internal {

// A face on an edge: the edge runs from face[corner] to face[(corner + 1) % 3] in it.
struct EdgeUse {
  int face;
  int corner;
};

class EdgeIndex {
 public:
  explicit EdgeIndex(const std::vector<std::array<int32_t, 3>>& faces);

  // Face f, with vertices t, onto its three edges, or off them.
  void Add(const std::array<int32_t, 3>& t, int f);
  void Remove(const std::array<int32_t, 3>& t, int f);

  // The faces on the undirected edge (a, b), in the order they were added.
  const std::vector<EdgeUse>& Uses(int32_t a, int32_t b) const;
  int Count(int32_t a, int32_t b) const { return static_cast<int>(Uses(a, b).size()); }

  // Every edge with a face, as (lo, hi), ascending: for passes whose outcome depends on the
  // order they visit the edges in.
  std::vector<std::pair<int32_t, int32_t>> SortedEdges() const;

  // visit(uses) for every edge with a face, in no particular order.
  template <typename Visit>
  void ForEach(Visit visit) const {
    for (const auto& [key, uses] : uses_) {
      if (!uses.empty()) visit(uses);
    }
  }

 private:
  static int64_t Key(int32_t a, int32_t b);
  std::unordered_map<int64_t, std::vector<EdgeUse>> uses_;
};

// Whether `face` runs its edge from corner `corner` from the lower vertex index to the higher:
// two faces on an edge are consistently oriented when they run it opposite ways.
inline bool RunsUpward(const std::array<int32_t, 3>& face, int corner) {
  return face[corner] < face[(corner + 1) % 3];
}

// The root of x in the union–find forest `parent`, halving paths on the way.
int FindRoot(std::vector<int>& parent, int x);

// Per vertex (of `vertex_count`), the fan each of its faces belongs to, as (face, fan) in
// ascending face order, fan 0 holding its lowest face: faces round a vertex are in one fan when
// they share an edge from it that is not in `cut` (sorted (lo, hi) pairs; null cuts none). A
// vertex is manifold when its faces form one fan.
std::vector<std::vector<std::pair<int, int>>> VertexFans(
    const std::vector<std::array<int32_t, 3>>& faces, size_t vertex_count,
    const std::set<std::array<int32_t, 2>>* cut = nullptr);

}  // namespace primesh::mesh::internal

#endif  // PRIMESH_SRC_MESH_EDGE_INDEX_H_
