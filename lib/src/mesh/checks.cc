// The mesh checks: manifoldness, degeneracy, self-intersections (over a uniform grid), cracks,
// orientation and watertightness.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "Eigen/Geometry"
#include "edge_index.h"
#include "primesh/mesh/mesh.h"

namespace primesh::mesh {
namespace {

using Eigen::Vector3d;

// Whether the open segment pq crosses the interior of triangle abc (Möller–Trumbore), with a
// relative margin so that touching along shared boundaries does not count.
bool SegmentHitsTriangle(const Vector3d& p, const Vector3d& q, const Vector3d& a, const Vector3d& b,
                         const Vector3d& c) {
  constexpr double kMargin = 1e-7;
  const Vector3d d = q - p, e1 = b - a, e2 = c - a;
  const Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-14 * d.norm() * e1.norm() * e2.norm()) return false;  // parallel
  const Vector3d s = p - a;
  const double u = s.dot(h) / det;
  if (u < kMargin || u > 1 - kMargin) return false;
  const Vector3d qv = s.cross(e1);
  const double v = d.dot(qv) / det;
  if (v < kMargin || u + v > 1 - kMargin) return false;
  const double t = e2.dot(qv) / det;
  return t > kMargin && t < 1 - kMargin;
}

// Whether the open 2D segments pq and ab cross at a point inside both (relative margin).
bool SegmentsCross(const Eigen::Vector2d& p, const Eigen::Vector2d& q, const Eigen::Vector2d& a,
                   const Eigen::Vector2d& b) {
  constexpr double kMargin = 1e-7;
  const Eigen::Vector2d d = q - p, e = b - a, s = a - p;
  const double den = d.x() * e.y() - d.y() * e.x();
  if (std::abs(den) < 1e-14 * d.norm() * e.norm()) return false;  // parallel
  const double t = (s.x() * e.y() - s.y() * e.x()) / den;
  const double u = (s.x() * d.y() - s.y() * d.x()) / den;
  return t > kMargin && t < 1 - kMargin && u > kMargin && u < 1 - kMargin;
}

// Whether x lies inside triangle abc, off its edges by a relative margin.
bool StrictlyInside(const Eigen::Vector2d& x, const Eigen::Vector2d& a, const Eigen::Vector2d& b,
                    const Eigen::Vector2d& c) {
  constexpr double kMargin = 1e-7;
  auto cross = [](const Eigen::Vector2d& u, const Eigen::Vector2d& v) {
    return u.x() * v.y() - u.y() * v.x();
  };
  const double area = cross(b - a, c - a);
  if (std::abs(area) < 1e-300) return false;
  const double l0 = cross(b - x, c - x) / area, l1 = cross(c - x, a - x) / area;
  return l0 > kMargin && l1 > kMargin && 1 - l0 - l1 > kMargin;
}

// Two triangles in one plane (the regions of one shape are meshed in one chart, so theirs are,
// to rounding) intersect where their interiors overlap: an edge of one crosses an edge of the
// other, or one holds the other's centroid (one inside the other, or both the same). The 3D test
// below sees none of this: every segment it tries lies in the other triangle's plane.
// `n` is the normal of f (not normalised).
bool CoplanarTrianglesOverlap(const TriangleMesh& m, size_t f, size_t g, const Vector3d& n) {
  const auto& F = m.faces[f];
  const auto& G = m.faces[g];
  int axis;
  n.cwiseAbs().maxCoeff(&axis);  // drop the coordinate the plane is steepest in
  auto flat = [&](int32_t v) {
    const Vector3d& x = m.vertices[v];
    return Eigen::Vector2d(x[(axis + 1) % 3], x[(axis + 2) % 3]);
  };
  const Eigen::Vector2d a[3] = {flat(F[0]), flat(F[1]), flat(F[2])};
  const Eigen::Vector2d b[3] = {flat(G[0]), flat(G[1]), flat(G[2])};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (SegmentsCross(a[i], a[(i + 1) % 3], b[j], b[(j + 1) % 3])) return true;
    }
  }
  return StrictlyInside((a[0] + a[1] + a[2]) / 3.0, b[0], b[1], b[2]) ||
         StrictlyInside((b[0] + b[1] + b[2]) / 3.0, a[0], a[1], a[2]);
}

// Whether the two triangles lie in one plane, to a relative tolerance; `nf` is f's normal.
bool Coplanar(const TriangleMesh& m, size_t f, size_t g, const Vector3d& nf) {
  constexpr double kTolerance = 1e-9;
  const auto& F = m.faces[f];
  const auto& G = m.faces[g];
  const Vector3d ng =
      (m.vertices[G[1]] - m.vertices[G[0]]).cross(m.vertices[G[2]] - m.vertices[G[0]]);
  const double nf_norm = nf.norm(), ng_norm = ng.norm();
  if (nf_norm == 0.0 || ng_norm == 0.0) return false;
  if (nf.cross(ng).norm() > kTolerance * nf_norm * ng_norm) return false;
  double reach = 0.0;
  for (int i = 0; i < 3; ++i) {
    reach = std::max({reach, (m.vertices[F[i]] - m.vertices[F[(i + 1) % 3]]).norm(),
                      (m.vertices[G[i]] - m.vertices[F[0]]).norm()});
  }
  for (int i = 0; i < 3; ++i) {
    if (std::abs(nf.dot(m.vertices[G[i]] - m.vertices[F[0]])) > kTolerance * nf_norm * reach) {
      return false;
    }
  }
  return true;
}

bool TrianglesIntersect(const TriangleMesh& m, size_t f, size_t g) {
  const auto& F = m.faces[f];
  const auto& G = m.faces[g];
  const Vector3d nf =
      (m.vertices[F[1]] - m.vertices[F[0]]).cross(m.vertices[F[2]] - m.vertices[F[0]]);
  if (Coplanar(m, f, g, nf)) return CoplanarTrianglesOverlap(m, f, g, nf);
  for (int i = 0; i < 3; ++i) {
    if (SegmentHitsTriangle(m.vertices[F[i]], m.vertices[F[(i + 1) % 3]], m.vertices[G[0]],
                            m.vertices[G[1]], m.vertices[G[2]]) ||
        SegmentHitsTriangle(m.vertices[G[i]], m.vertices[G[(i + 1) % 3]], m.vertices[F[0]],
                            m.vertices[F[1]], m.vertices[F[2]])) {
      return true;
    }
  }
  return false;
}

}  // namespace

MeshChecks CheckMesh(const TriangleMesh& mesh,
                     const std::vector<std::array<int32_t, 2>>* free_boundary_edges,
                     size_t max_pair_tests) {
  MeshChecks c;
  const size_t nf = mesh.faces.size(), nv = mesh.vertices.size();
  Eigen::AlignedBox3d box;
  for (const Vector3d& v : mesh.vertices) box.extend(v);
  const double diagonal = nv ? box.diagonal().norm() : 0.0;
  for (size_t f = 0; f < nf; ++f) {
    const auto& t = mesh.faces[f];
    const Vector3d n = (mesh.vertices[t[1]] - mesh.vertices[t[0]])
                           .cross(mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2] || n.norm() < 1e-12 * diagonal * diagonal) {
      ++c.degenerate_faces;
    }
  }
  const internal::EdgeIndex edges(mesh.faces);
  std::vector<int> parent(nf);
  std::iota(parent.begin(), parent.end(), 0);
  edges.ForEach([&](const std::vector<internal::EdgeUse>& faces) {
    if (faces.size() == 1) {
      ++c.boundary_edges;
      const auto& t = mesh.faces[faces[0].face];
      const int32_t a = t[faces[0].corner], b = t[(faces[0].corner + 1) % 3];
      const std::array<int32_t, 2> e = {std::min(a, b), std::max(a, b)};
      if (free_boundary_edges == nullptr ||
          !std::binary_search(free_boundary_edges->begin(), free_boundary_edges->end(), e)) {
        ++c.crack_edges;
      }
    }
    if (faces.size() > 2) ++c.non_manifold_edges;
    if (faces.size() == 2 && internal::RunsUpward(mesh.faces[faces[0].face], faces[0].corner) ==
                                 internal::RunsUpward(mesh.faces[faces[1].face], faces[1].corner)) {
      ++c.inconsistent_edges;
    }
    for (size_t k = 1; k < faces.size(); ++k) {
      parent[internal::FindRoot(parent, faces[k].face)] = internal::FindRoot(parent, faces[0].face);
    }
  });
  if (free_boundary_edges == nullptr) c.crack_edges = 0;
  for (size_t f = 0; f < nf; ++f)
    c.components += internal::FindRoot(parent, static_cast<int>(f)) == static_cast<int>(f);

  // Vertex manifoldness: the faces round a vertex form one fan.
  for (const auto& fans : internal::VertexFans(mesh.faces, nv)) {
    if (std::any_of(fans.begin(), fans.end(), [](const auto& f) { return f.second > 0; })) {
      ++c.non_manifold_vertices;
    }
  }

  // Self-intersections: triangles binned into a grid of about one triangle per cell.
  c.self_intersection_checked = true;
  if (nf > 1) {
    const double cell = std::max(diagonal / std::cbrt(static_cast<double>(nf)), 1e-12);
    auto key = [&](const Vector3d& p) {
      const Eigen::Vector3d q = (p - box.min()) / cell;
      return Eigen::Vector3i(static_cast<int>(q.x()), static_cast<int>(q.y()),
                             static_cast<int>(q.z()));
    };
    std::unordered_map<int64_t, std::vector<int>> grid;
    auto hash = [](const Eigen::Vector3i& k) {
      return (static_cast<int64_t>(k.x()) * 73856093) ^ (static_cast<int64_t>(k.y()) * 19349663) ^
             (static_cast<int64_t>(k.z()) * 83492791);
    };
    std::vector<Eigen::AlignedBox3d> boxes(nf);
    for (size_t f = 0; f < nf; ++f) {
      for (int i = 0; i < 3; ++i) boxes[f].extend(mesh.vertices[mesh.faces[f][i]]);
      const Eigen::Vector3i lo = key(boxes[f].min()), hi = key(boxes[f].max());
      for (int x = lo.x(); x <= hi.x(); ++x)
        for (int y = lo.y(); y <= hi.y(); ++y)
          for (int z = lo.z(); z <= hi.z(); ++z)
            grid[hash({x, y, z})].push_back(static_cast<int>(f));
    }
    size_t tests = 0;
    for (const auto& [h, cell_faces] : grid) {
      for (size_t i = 0; i < cell_faces.size() && c.self_intersection_checked; ++i) {
        for (size_t j = i + 1; j < cell_faces.size(); ++j) {
          const int f = cell_faces[i], g = cell_faces[j];
          if (!boxes[f].intersects(boxes[g])) continue;
          // Test each pair once: in the cell of the overlap's lower corner.
          if (hash(key(boxes[f].intersection(boxes[g]).min())) != h) continue;
          // Triangles that share a vertex, or a position (the copies of a vertex split per fan),
          // meet there and are not tested.
          bool adjacent = false;
          for (int32_t a : mesh.faces[f])
            for (int32_t b : mesh.faces[g]) adjacent |= mesh.vertices[a] == mesh.vertices[b];
          if (adjacent) continue;
          if (++tests > max_pair_tests) {
            c.self_intersection_checked = false;
            break;
          }
          c.self_intersections += TrianglesIntersect(mesh, f, g);
        }
      }
    }
  }
  c.edge_manifold = c.non_manifold_edges == 0;
  c.vertex_manifold = c.non_manifold_vertices == 0;
  c.consistently_oriented = c.inconsistent_edges == 0;
  c.closed = nf > 0 && c.boundary_edges == 0;
  c.watertight = c.closed && c.edge_manifold && c.vertex_manifold && c.consistently_oriented &&
                 c.self_intersections == 0 && c.degenerate_faces == 0;
  return c;
}

}  // namespace primesh::mesh
