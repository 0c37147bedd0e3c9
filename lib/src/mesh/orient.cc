// Consistent orientation across regions, then outward (closed parts) or towards the sensor.
#include <algorithm>
#include <map>
#include <optional>
#include <queue>
#include <tuple>
#include <vector>

#include "Eigen/Geometry"
#include "edge_index.h"
#include "primesh/mesh/mesh.h"

namespace primesh::mesh::internal {

void Orient(TriangleMesh& mesh, const std::vector<int>& face_region,
            const std::optional<cloud::Viewpoint>& viewpoint) {
  const size_t nf = mesh.faces.size();
  if (nf == 0) return;
  int regions = 0;
  for (int r : face_region) regions = std::max(regions, r + 1);
  const EdgeIndex edges(mesh.faces);
  // Region graph: two regions across a two-face edge want opposite directions there. Each pair
  // of regions decides by the majority of its shared edges (a few edges zipped across a fold
  // must not outvote the curve), and the regions are visited strongest pair first (a maximum
  // spanning tree), so that a weakly joined region does not decide for a strongly joined one.
  std::map<std::pair<int, int>, int> balance;  // (ra < rb) → edges wanting a flip − the others
  edges.ForEach([&](const std::vector<EdgeUse>& faces) {
    if (faces.size() != 2) return;
    const int ra = face_region[faces[0].face], rb = face_region[faces[1].face];
    if (ra == rb) return;
    const bool same = RunsUpward(mesh.faces[faces[0].face], faces[0].corner) ==
                      RunsUpward(mesh.faces[faces[1].face], faces[1].corner);
    balance[{std::min(ra, rb), std::max(ra, rb)}] += same ? 1 : -1;
  });
  std::vector<std::vector<std::tuple<int, bool, int>>> graph(regions);  // (other, flip, weight)
  for (const auto& [pair, b] : balance) {
    if (b == 0) continue;
    graph[pair.first].push_back({pair.second, b > 0, std::abs(b)});
    graph[pair.second].push_back({pair.first, b > 0, std::abs(b)});
  }
  std::vector<int> flip(regions, -1), component(regions, -1);
  int components = 0;
  for (int r = 0; r < regions; ++r) {
    if (flip[r] >= 0) continue;
    flip[r] = 0;
    component[r] = components;
    // (weight, region to reach, its flip); ties broken by the region index, for determinism.
    std::priority_queue<std::tuple<int, int, int>> queue;
    auto push = [&](int x) {
      for (const auto& [y, must_flip, weight] : graph[x]) {
        if (flip[y] < 0) queue.push({weight, -y, flip[x] ^ static_cast<int>(must_flip)});
      }
    };
    push(r);
    while (!queue.empty()) {
      const auto [weight, negative_y, y_flip] = queue.top();
      queue.pop();
      const int y = -negative_y;
      if (flip[y] >= 0) continue;
      flip[y] = y_flip;
      component[y] = components;
      push(y);
    }
    ++components;
  }
  for (size_t f = 0; f < nf; ++f) {
    if (flip[face_region[f]]) std::swap(mesh.faces[f][1], mesh.faces[f][2]);
  }
  // Per component: closed → positive volume; open → facing the viewpoint (if any).
  std::vector<double> volume(components, 0.0), facing(components, 0.0);
  std::vector<uint8_t> open(components, 0);
  edges.ForEach([&](const std::vector<EdgeUse>& faces) {
    if (faces.size() == 1) open[component[face_region[faces[0].face]]] = 1;
  });
  for (size_t f = 0; f < nf; ++f) {
    const Eigen::Vector3d& a = mesh.vertices[mesh.faces[f][0]];
    const Eigen::Vector3d& b = mesh.vertices[mesh.faces[f][1]];
    const Eigen::Vector3d& c = mesh.vertices[mesh.faces[f][2]];
    const int k = component[face_region[f]];
    volume[k] += a.dot(b.cross(c)) / 6.0;
    if (viewpoint) facing[k] += (b - a).cross(c - a).dot(viewpoint->origin - (a + b + c) / 3.0);
  }
  for (size_t f = 0; f < nf; ++f) {
    const int k = component[face_region[f]];
    const bool reverse = open[k] ? (viewpoint && facing[k] < 0) : volume[k] < 0;
    if (reverse) std::swap(mesh.faces[f][1], mesh.faces[f][2]);
  }
}

}  // namespace primesh::mesh::internal
