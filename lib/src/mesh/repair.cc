// Cap flips within a region, and the zipping of cracks between regions (see repair.h).
#include "repair.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <unordered_map>

#include "Eigen/Geometry"

namespace primesh::mesh::internal {
namespace {

using Eigen::Vector3d;

int64_t Key(int a, int b) { return (static_cast<int64_t>(a) << 32) | static_cast<uint32_t>(b); }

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
  return removed;
}

}  // namespace primesh::mesh::internal
