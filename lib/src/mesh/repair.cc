// Cap flips within a region, and the zipping of cracks between regions (see repair.h).
#include "repair.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "Eigen/Geometry"
#include "edge_index.h"

namespace primesh::mesh::internal {
namespace {

using Eigen::Vector3d;

int64_t Key(int a, int b) { return (static_cast<int64_t>(a) << 32) | static_cast<uint32_t>(b); }

// Removes the faces marked in `drop`, keeping the per-face arrays in step.
void DropFaces(const std::vector<uint8_t>& drop, TriangleMesh& mesh,
               std::vector<int>& face_region) {
  size_t out = 0;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (drop[f]) continue;
    mesh.faces[out] = mesh.faces[f];
    mesh.face_primitive[out] = mesh.face_primitive[f];
    face_region[out] = face_region[f];
    ++out;
  }
  mesh.faces.resize(out);
  mesh.face_primitive.resize(out);
  face_region.resize(out);
}

}  // namespace

size_t FlipCaps(const std::vector<Vector3d>& vertices, std::vector<std::array<int, 3>>& triangles,
                double ratio) {
  // Directed edge → (face, local index of the edge's first vertex).
  std::unordered_map<int64_t, std::pair<int, int>> edge;
  auto index = [&](int f) {
    for (int i = 0; i < 3; ++i) {
      edge[Key(triangles[f][i], triangles[f][(i + 1) % 3])] = {f, i};
    }
  };
  auto unindex = [&](int f) {
    for (int i = 0; i < 3; ++i) edge.erase(Key(triangles[f][i], triangles[f][(i + 1) % 3]));
  };
  for (size_t f = 0; f < triangles.size(); ++f) index(static_cast<int>(f));
  auto normal = [&](int a, int b, int c) {
    return (vertices[b] - vertices[a]).cross(vertices[c] - vertices[a]);
  };
  size_t flips = 0;
  // A flip can make a neighbour a cap in turn; each pass is bounded, and a few passes suffice.
  for (int pass = 0; pass < 4; ++pass) {
    size_t flipped = 0;
    for (size_t f = 0; f < triangles.size(); ++f) {
      const std::array<int, 3> t = triangles[f];
      // The longest edge (v, w) and the vertex u opposite it: (u, v, w) in the face's order.
      int at = 0;
      double longest = -1.0;
      for (int i = 0; i < 3; ++i) {
        const double l = (vertices[t[(i + 2) % 3]] - vertices[t[(i + 1) % 3]]).squaredNorm();
        if (l > longest) longest = l, at = i;
      }
      const int u = t[at], v = t[(at + 1) % 3], w = t[(at + 2) % 3];
      const double length = std::sqrt(longest);
      if (!(length > 0.0)) continue;
      const double height = normal(u, v, w).norm() / length;
      if (height > ratio * length) continue;
      auto across = edge.find(Key(w, v));
      if (across == edge.end()) continue;
      const int g = across->second.first;
      const int x = triangles[g][(across->second.second + 2) % 3];
      if (x == u || edge.count(Key(u, x)) || edge.count(Key(x, u))) continue;
      // The two new triangles halve g: both must face as g does.
      const Vector3d ng = normal(w, v, x);
      const Vector3d n1 = normal(u, v, x), n2 = normal(u, x, w);
      if (n1.dot(ng) <= 0.0 || n2.dot(ng) <= 0.0) continue;
      unindex(static_cast<int>(f));
      unindex(g);
      triangles[f] = {u, v, x};
      triangles[g] = {u, x, w};
      index(static_cast<int>(f));
      index(g);
      ++flipped;
    }
    flips += flipped;
    if (flipped == 0) break;
  }
  return flips;
}

size_t RemoveDoubledFaces(TriangleMesh& mesh, std::vector<int>& face_region) {
  std::map<std::array<int32_t, 3>, std::vector<size_t>> by_vertices;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    std::array<int32_t, 3> key = mesh.faces[f];
    std::sort(key.begin(), key.end());
    by_vertices[key].push_back(f);
  }
  std::vector<uint8_t> drop(mesh.faces.size(), 0);
  size_t removed = 0;
  for (const auto& [key, faces] : by_vertices) {
    if (faces.size() < 2) continue;
    bool regions_differ = false;
    for (size_t f : faces) regions_differ |= face_region[f] != face_region[faces[0]];
    if (!regions_differ) continue;
    for (size_t f : faces) drop[f] = 1, ++removed;
  }
  if (removed == 0) return 0;
  DropFaces(drop, mesh, face_region);
  return removed;
}

namespace {

struct OpenEdge {
  int32_t a, b;  // in the order its face runs it
  int face;
};

// The one-face edges not on `free_edges`, in a deterministic order.
std::vector<OpenEdge> OpenEdges(const TriangleMesh& mesh, const EdgeIndex& index,
                                const std::vector<std::array<int32_t, 2>>& free_edges) {
  std::vector<OpenEdge> open;
  for (const auto& [lo, hi] : index.SortedEdges()) {
    const std::vector<EdgeUse>& uses = index.Uses(lo, hi);
    if (uses.size() != 1) continue;
    if (std::binary_search(free_edges.begin(), free_edges.end(), std::array<int32_t, 2>{lo, hi})) {
      continue;
    }
    const auto& t = mesh.faces[uses[0].face];
    open.push_back({t[uses[0].corner], t[(uses[0].corner + 1) % 3], uses[0].face});
  }
  return open;
}

// Open-edge vertices binned by position, with the regions whose open edges they end.
class OpenVertices {
 public:
  OpenVertices(const TriangleMesh& mesh, const std::vector<int>& face_region,
               const std::vector<OpenEdge>& open, double cell)
      : cell_(cell) {
    for (const OpenEdge& e : open) {
      for (int32_t v : {e.a, e.b}) {
        std::vector<int>& r = regions_[v];
        if (r.empty()) grid_[CellOf(mesh.vertices[v])].push_back(v);
        if (std::find(r.begin(), r.end(), face_region[e.face]) == r.end()) {
          r.push_back(face_region[e.face]);
        }
      }
    }
  }

  void AddRegions(int32_t v, const std::vector<int>& more) {
    std::vector<int> copy = more;  // `more` may be an entry of regions_, which this can move
    std::vector<int>& r = regions_[v];
    for (int x : copy) {
      if (std::find(r.begin(), r.end(), x) == r.end()) r.push_back(x);
    }
  }

  const std::vector<int>* Regions(int32_t v) const {
    auto it = regions_.find(v);
    return it == regions_.end() ? nullptr : &it->second;
  }

  // Calls visit(v) for every open vertex in the cells that the box [lo, hi] touches.
  template <typename Visit>
  void Near(const Vector3d& lo, const Vector3d& hi, Visit visit) const {
    const Eigen::Vector3i a = Cell(lo), b = Cell(hi);
    for (int x = a.x(); x <= b.x(); ++x) {
      for (int y = a.y(); y <= b.y(); ++y) {
        for (int z = a.z(); z <= b.z(); ++z) {
          auto it = grid_.find(Hash({x, y, z}));
          if (it == grid_.end()) continue;
          for (int32_t v : it->second) visit(v);
        }
      }
    }
  }

 private:
  Eigen::Vector3i Cell(const Vector3d& p) const {
    return (p / cell_).array().floor().cast<int>().matrix();
  }
  static int64_t Hash(const Eigen::Vector3i& c) {
    return (static_cast<int64_t>(c.x()) * 73856093) ^ (static_cast<int64_t>(c.y()) * 19349663) ^
           (static_cast<int64_t>(c.z()) * 83492791);
  }
  int64_t CellOf(const Vector3d& p) const { return Hash(Cell(p)); }

  double cell_;
  std::unordered_map<int64_t, std::vector<int32_t>> grid_;
  std::unordered_map<int32_t, std::vector<int>> regions_;
};

bool Disjoint(const std::vector<int>& a, const std::vector<int>& b) {
  for (int x : a) {
    if (std::find(b.begin(), b.end(), x) != b.end()) return false;
  }
  return true;
}

double CellSize(const TriangleMesh& mesh, const std::vector<OpenEdge>& open, double tolerance) {
  double sum = 0.0;
  for (const OpenEdge& e : open) sum += (mesh.vertices[e.a] - mesh.vertices[e.b]).norm();
  return std::max(tolerance, sum / static_cast<double>(std::max<size_t>(1, open.size())));
}

// Whether the face `after` (an edit of `before`) still faces within about 84° of the way it
// did, so that a zip does not fold a face over its neighbours.
bool KeepsFacing(const TriangleMesh& mesh, const std::array<int32_t, 3>& before,
                 const std::array<int32_t, 3>& after) {
  auto normal = [&](const std::array<int32_t, 3>& t) {
    return (mesh.vertices[t[1]] - mesh.vertices[t[0]])
        .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
  };
  const Vector3d n0 = normal(before), n1 = normal(after);
  return n0.dot(n1) > 0.1 * n0.norm() * n1.norm();
}

bool Runs(const std::array<int32_t, 3>& t, int32_t a, int32_t b) {
  for (int i = 0; i < 3; ++i) {
    if (t[i] == a && t[(i + 1) % 3] == b) return true;
  }
  return false;
}

// How each pair of regions is oriented relative to the other, by the vote of the edges they
// share (as Orient will decide it): a zip that would join them the other way is not made, or
// it would leave an edge whose two faces run it the same way.
class PairVotes {
 public:
  PairVotes(const TriangleMesh& mesh, const std::vector<int>& face_region, const EdgeIndex& index)
      : mesh_(mesh), face_region_(face_region) {
    index.ForEach([&](const std::vector<EdgeUse>& uses) {
      if (uses.size() != 2) return;
      const auto& t = mesh.faces[uses[0].face];
      const auto& u = mesh.faces[uses[1].face];
      for (int i = 0; i < 3; ++i) {
        const int32_t a = t[i], b = t[(i + 1) % 3];
        if (std::find(u.begin(), u.end(), a) == u.end() ||
            std::find(u.begin(), u.end(), b) == u.end()) {
          continue;
        }
        Vote(face_region[uses[0].face], true, face_region[uses[1].face], Runs(u, a, b));
        return;
      }
    });
  }
  // Whether a face of region ra running the edge forward (or not) and one of rb running it
  // `b_forward` agree with the pair's vote so far.
  bool Agrees(int ra, bool a_forward, int rb, bool b_forward) const {
    if (ra == rb) return a_forward != b_forward;
    auto it = balance_.find({std::min(ra, rb), std::max(ra, rb)});
    const int b = it == balance_.end() ? 0 : it->second;
    const bool same = a_forward == b_forward;
    return b == 0 || (b > 0) == same;
  }
  void Vote(int ra, bool a_forward, int rb, bool b_forward) {
    if (ra == rb) return;
    balance_[{std::min(ra, rb), std::max(ra, rb)}] += a_forward == b_forward ? 1 : -1;
  }
  // Whether face `t` of region `r`, about to run edge (a, b), agrees with the face already on
  // that edge (if one of another region is); records the vote when `record`.
  bool Check(const std::array<int32_t, 3>& t, int r, int32_t a, int32_t b, const EdgeIndex& index,
             bool record) {
    const std::vector<EdgeUse>& on = index.Uses(a, b);
    if (on.size() != 1) return true;
    const int g = on[0].face;
    const bool ok = Agrees(r, Runs(t, a, b), face_region_[g], Runs(mesh_.faces[g], a, b));
    if (ok && record) Vote(r, Runs(t, a, b), face_region_[g], Runs(mesh_.faces[g], a, b));
    return ok;
  }

 private:
  const TriangleMesh& mesh_;
  const std::vector<int>& face_region_;
  std::map<std::pair<int, int>, int> balance_;
};

// One pass of vertex-onto-vertex welding; returns the number of vertices merged away. A merge
// that would give an edge a third face, or collapse a face, is not made.
size_t MergePass(TriangleMesh& mesh, std::vector<int>& face_region,
                 std::vector<std::array<int32_t, 2>>& free_edges, double tolerance) {
  EdgeIndex edges(mesh.faces);
  const std::vector<OpenEdge> open = OpenEdges(mesh, edges, free_edges);
  if (open.empty()) return 0;
  OpenVertices index(mesh, face_region, open, CellSize(mesh, open, tolerance));
  std::unordered_map<int32_t, std::vector<int>> faces_of;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int32_t v : mesh.faces[f]) faces_of[v].push_back(static_cast<int>(f));
  }
  PairVotes votes(mesh, face_region, edges);
  std::vector<int32_t> ends;
  for (const OpenEdge& e : open) ends.push_back(e.a), ends.push_back(e.b);
  std::sort(ends.begin(), ends.end());
  ends.erase(std::unique(ends.begin(), ends.end()), ends.end());
  std::unordered_map<int32_t, int32_t> onto;
  // Whether moving u's faces onto w keeps every edge at two faces or fewer.
  auto can_merge = [&](int32_t u, int32_t w) {
    std::unordered_map<int32_t, int> moved;  // u's neighbour → faces on (u, neighbour)
    for (int f : faces_of[u]) {
      const std::array<int32_t, 3>& t = mesh.faces[f];
      if (t[0] == w || t[1] == w || t[2] == w) return false;  // the face would collapse
      for (int32_t y : t) {
        if (y != u) moved[y] = edges.Count(u, y);
      }
      // Nor may a face turn over (or nearly vanish): it would fold onto its neighbours.
      std::array<int32_t, 3> after = t;
      for (int32_t& v : after) v = v == u ? w : v;
      if (!KeepsFacing(mesh, t, after)) return false;
      for (int32_t y : after) {
        if (y != w && !votes.Check(after, face_region[f], w, y, edges, false)) return false;
      }
    }
    for (const auto& [y, c] : moved) {
      if (c + edges.Count(w, y) > 2) return false;
    }
    return true;
  };
  const Vector3d reach = Vector3d::Constant(tolerance);
  for (int32_t u : ends) {
    if (onto.count(u)) continue;
    const Vector3d& p = mesh.vertices[u];
    std::vector<std::pair<double, int32_t>> near;
    index.Near(p - reach, p + reach, [&](int32_t w) {
      if (w == u || onto.count(w)) return;
      const double d = (mesh.vertices[w] - p).norm();
      if (d < tolerance && Disjoint(*index.Regions(u), *index.Regions(w))) near.push_back({d, w});
    });
    std::sort(near.begin(), near.end());
    for (const auto& [d, w] : near) {
      if (!can_merge(u, w)) continue;
      for (int f : faces_of[u]) {
        edges.Remove(mesh.faces[f], f);
        for (int32_t& v : mesh.faces[f]) v = v == u ? w : v;
        for (int32_t y : mesh.faces[f]) {
          if (y != w) votes.Check(mesh.faces[f], face_region[f], w, y, edges, true);
        }
        edges.Add(mesh.faces[f], f);
        faces_of[w].push_back(f);
      }
      faces_of[u].clear();
      index.AddRegions(w, *index.Regions(u));
      onto[u] = w;
      break;
    }
  }
  if (onto.empty()) return 0;
  std::vector<std::array<int32_t, 2>> moved;
  for (const std::array<int32_t, 2>& e : free_edges) {
    auto map = [&](int32_t v) {
      auto it = onto.find(v);
      return it == onto.end() ? v : it->second;
    };
    const int32_t a = map(e[0]), b = map(e[1]);
    if (a != b) moved.push_back({std::min(a, b), std::max(a, b)});
  }
  std::sort(moved.begin(), moved.end());
  moved.erase(std::unique(moved.begin(), moved.end()), moved.end());
  free_edges = std::move(moved);
  return onto.size();
}

// One pass of T-junction splits, at most one edge per face; returns the number of edges split.
// A split that would give an edge a third face is not made.
size_t SplitPass(TriangleMesh& mesh, std::vector<int>& face_region,
                 const std::vector<std::array<int32_t, 2>>& free_edges, double tolerance) {
  EdgeIndex edges(mesh.faces);
  const std::vector<OpenEdge> open = OpenEdges(mesh, edges, free_edges);
  if (open.empty()) return 0;
  const OpenVertices index(mesh, face_region, open, CellSize(mesh, open, tolerance));
  PairVotes votes(mesh, face_region, edges);
  std::vector<uint8_t> touched(mesh.faces.size(), 0);
  size_t splits = 0;
  for (const OpenEdge& e : open) {
    if (touched[e.face]) continue;
    const Vector3d& a = mesh.vertices[e.a];
    const Vector3d& b = mesh.vertices[e.b];
    const Vector3d ab = b - a;
    const double length = ab.norm();
    if (!(length > 0.0)) continue;
    const double reach = std::min(tolerance, 0.25 * length);
    const int region = face_region[e.face];
    const std::array<int32_t, 3> t = mesh.faces[e.face];
    int c = 0;
    while (t[c] == e.a || t[c] == e.b) ++c;
    const int32_t apex = t[c];
    std::vector<std::pair<double, int32_t>> on;
    const Vector3d margin = Vector3d::Constant(reach);
    index.Near(a.cwiseMin(b) - margin, a.cwiseMax(b) + margin, [&](int32_t v) {
      if (v == t[0] || v == t[1] || v == t[2]) return;
      const std::vector<int>& r = *index.Regions(v);
      if (std::all_of(r.begin(), r.end(), [&](int x) { return x == region; })) return;
      const Vector3d& p = mesh.vertices[v];
      const double s = (p - a).dot(ab) / (length * length);
      // Not at the very ends: a vertex there is a or b's to weld with. Unless it is already
      // their neighbour along the other side's open edge (which is why the weld was not made: a
      // corner and a curve point a few millimetres from it, both the other region's): then the
      // split gives that open edge its second face, where leaving it gave a crack.
      if (!(s > 0.0 && s < 1.0)) return;
      if (s <= 0.01 && edges.Count(e.a, v) != 1) return;
      if (s >= 0.99 && edges.Count(v, e.b) != 1) return;
      if ((a + s * ab - p).norm() > reach) return;
      if (edges.Count(v, apex) > 0) return;  // the fan's spoke would be a third face's edge
      on.push_back({s, v});
    });
    if (on.empty()) continue;
    std::sort(on.begin(), on.end());
    // The fan a, v1, …, vk, b about the apex, each triangle in the face's order (a, b, apex).
    std::vector<int32_t> chain = {e.a};
    for (const auto& [s, v] : on) chain.push_back(v);
    chain.push_back(e.b);
    bool fits = true;
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      const std::array<int32_t, 3> piece = {chain[k], chain[k + 1], apex};
      fits &= edges.Count(chain[k], chain[k + 1]) < 2;
      fits &= KeepsFacing(mesh, t, piece);
      fits &= votes.Check(piece, region, chain[k], chain[k + 1], edges, false);
    }
    if (!fits) continue;
    for (size_t k = 0; k + 1 < chain.size(); ++k) {
      votes.Check({chain[k], chain[k + 1], apex}, region, chain[k], chain[k + 1], edges, true);
    }
    touched[e.face] = 1;
    edges.Remove(t, e.face);
    mesh.faces[e.face] = {chain[0], chain[1], apex};
    edges.Add(mesh.faces[e.face], e.face);
    for (size_t k = 1; k + 1 < chain.size(); ++k) {
      mesh.faces.push_back({chain[k], chain[k + 1], apex});
      edges.Add(mesh.faces.back(), static_cast<int>(mesh.faces.size() - 1));
      mesh.face_primitive.push_back(mesh.face_primitive[e.face]);
      face_region.push_back(region);
      touched.push_back(1);
    }
    ++splits;
  }
  return splits;
}

}  // namespace

ZipStats ZipCracks(TriangleMesh& mesh, std::vector<int>& face_region,
                   std::vector<std::array<int32_t, 2>>& free_edges, double tolerance) {
  ZipStats stats;
  if (!(tolerance > 0.0)) return stats;
  for (int pass = 0; pass < 8; ++pass) {
    const size_t merged = MergePass(mesh, face_region, free_edges, tolerance);
    const size_t split = SplitPass(mesh, face_region, free_edges, tolerance);
    stats.merged_vertices += merged;
    stats.split_edges += split;
    if (merged == 0 && split == 0) break;
  }
  return stats;
}

std::vector<std::array<int32_t, 3>> UnmatchedOpenEdges(
    const TriangleMesh& mesh, const std::vector<int>& face_region,
    const std::vector<std::array<int32_t, 2>>& free_edges, double tolerance) {
  const EdgeIndex index(mesh.faces);
  std::vector<OpenEdge> open;  // every one-face edge, free or not
  for (const auto& [lo, hi] : index.SortedEdges()) {
    const std::vector<EdgeUse>& uses = index.Uses(lo, hi);
    if (uses.size() == 1) open.push_back({lo, hi, uses[0].face});
  }
  auto is_free = [&](const OpenEdge& e) {
    return std::binary_search(free_edges.begin(), free_edges.end(),
                              std::array<int32_t, 2>{e.a, e.b});
  };
  std::vector<std::array<int32_t, 3>> added;
  // Open edges not free are few after zipping, so each is compared with every open edge.
  for (const OpenEdge& e : open) {
    if (is_free(e)) continue;
    const Vector3d& a = mesh.vertices[e.a];
    const Vector3d ab = mesh.vertices[e.b] - a;
    const double length = ab.norm();
    if (!(length > 0.0)) continue;
    const Vector3d u = ab / length;
    bool matched = false;
    for (const OpenEdge& f : open) {
      if (face_region[f.face] == face_region[e.face]) continue;
      const Vector3d& p = mesh.vertices[f.a];
      const Vector3d& q = mesh.vertices[f.b];
      const Vector3d pq = q - p;
      // Alongside: within 30° of e's direction, overlapping it along e, and within `tolerance`.
      if (std::abs(pq.dot(u)) < 0.87 * pq.norm()) continue;
      const double s0 = (p - a).dot(u), s1 = (q - a).dot(u);
      if (std::max(s0, s1) <= 0.0 || std::min(s0, s1) >= length) continue;
      const double mid =
          std::clamp(0.5 * (std::max(0.0, std::min(s0, s1)) + std::min(length, std::max(s0, s1))),
                     0.0, length);
      // The point of f at e's parameter `mid`, and its distance from e's line.
      const double t = std::abs(s1 - s0) > 0.0 ? (mid - s0) / (s1 - s0) : 0.0;
      const Vector3d x = p + std::clamp(t, 0.0, 1.0) * pq;
      if ((x - a - (x - a).dot(u) * u).norm() <= tolerance) {
        matched = true;
        break;
      }
    }
    if (!matched) added.push_back({e.a, e.b, e.face});
  }
  return added;
}

size_t RemoveNonManifoldFaces(TriangleMesh& mesh, std::vector<int>& face_region) {
  const EdgeIndex index(mesh.faces);
  std::unordered_map<int, size_t> region_size;
  for (int r : face_region) ++region_size[r];
  std::vector<uint8_t> drop(mesh.faces.size(), 0);
  size_t removed = 0;
  for (const auto& [lo, hi] : index.SortedEdges()) {
    std::vector<int> faces;
    for (const EdgeUse& u : index.Uses(lo, hi)) {
      if (!drop[u.face]) faces.push_back(u.face);
    }
    if (faces.size() <= 2) continue;
    // Regions on the edge: the ones that run through it first, then the larger.
    std::map<int, std::vector<int>> by_region;
    for (int f : faces) by_region[face_region[f]].push_back(f);
    std::vector<std::pair<int, std::vector<int>>> order(by_region.begin(), by_region.end());
    std::stable_sort(order.begin(), order.end(), [&](const auto& x, const auto& y) {
      if (x.second.size() != y.second.size()) return x.second.size() > y.second.size();
      return region_size[x.first] > region_size[y.first];
    });
    // Keep two faces: the first region's (both, or its one and the next region's first).
    size_t kept = 0;
    for (const auto& [region, list] : order) {
      const bool keep = kept == 0 || (kept == 1 && list.size() == 1);
      for (int f : list) {
        if (keep && kept < 2) {
          ++kept;
        } else {
          drop[f] = 1;
          ++removed;
        }
      }
    }
  }
  if (removed == 0) return 0;
  DropFaces(drop, mesh, face_region);
  return removed;
}

SeparateStats SeparateFans(TriangleMesh& mesh, std::vector<std::array<int32_t, 2>>& free_edges) {
  SeparateStats stats;
  std::set<std::array<int32_t, 2>> cut;
  // The one face of each free edge, and where in it the edge starts, to follow the copies.
  std::vector<std::pair<int, int>> free_face(free_edges.size(), {-1, -1});
  {
    const EdgeIndex edges(mesh.faces);
    for (const auto& [a, b] : edges.SortedEdges()) {
      const std::vector<EdgeUse>& uses = edges.Uses(a, b);
      if (uses.size() != 2) continue;
      if (RunsUpward(mesh.faces[uses[0].face], uses[0].corner) ==
          RunsUpward(mesh.faces[uses[1].face], uses[1].corner)) {
        cut.insert({a, b});
      }
    }
    for (size_t e = 0; e < free_edges.size(); ++e) {
      const std::vector<EdgeUse>& uses = edges.Uses(free_edges[e][0], free_edges[e][1]);
      if (uses.size() == 1) free_face[e] = {uses[0].face, uses[0].corner};
    }
  }
  stats.cut_edges = cut.size();
  const auto fans = VertexFans(mesh.faces, mesh.vertices.size(), &cut);
  for (size_t v = 0; v < fans.size(); ++v) {
    std::map<int, int32_t> copy_of_fan;
    for (const auto& [f, fan] : fans[v]) {
      if (fan == 0) continue;
      auto [it, inserted] =
          copy_of_fan.try_emplace(fan, static_cast<int32_t>(mesh.vertices.size()));
      if (inserted) {
        mesh.vertices.push_back(mesh.vertices[v]);
        ++stats.split_vertices;
      }
      for (int32_t& w : mesh.faces[f]) {
        if (w == static_cast<int32_t>(v)) w = it->second;
      }
    }
  }
  for (size_t e = 0; e < free_edges.size(); ++e) {
    const auto [f, corner] = free_face[e];
    if (f < 0) continue;
    const int32_t a = mesh.faces[f][corner], b = mesh.faces[f][(corner + 1) % 3];
    free_edges[e] = {std::min(a, b), std::max(a, b)};
  }
  std::sort(free_edges.begin(), free_edges.end());
  return stats;
}

void CompactVertices(TriangleMesh& mesh, std::vector<std::array<int32_t, 2>>& free_edges) {
  std::vector<int32_t> renumber(mesh.vertices.size(), -1);
  for (const std::array<int32_t, 3>& t : mesh.faces) {
    for (int32_t v : t) renumber[v] = 0;
  }
  int32_t next = 0;
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (renumber[v] < 0) continue;
    renumber[v] = next;
    mesh.vertices[next++] = mesh.vertices[v];
  }
  mesh.vertices.resize(next);
  for (std::array<int32_t, 3>& t : mesh.faces) {
    for (int32_t& v : t) v = renumber[v];
  }
  std::vector<std::array<int32_t, 2>> kept;
  for (const std::array<int32_t, 2>& e : free_edges) {
    if (renumber[e[0]] >= 0 && renumber[e[1]] >= 0)
      kept.push_back({renumber[e[0]], renumber[e[1]]});
  }
  std::sort(kept.begin(), kept.end());  // renumbering keeps the order of (lo, hi)
  free_edges = std::move(kept);
}

}  // namespace primesh::mesh::internal
