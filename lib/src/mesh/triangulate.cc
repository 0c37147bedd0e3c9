// CGAL's 2D meshing (GPL-3.0-or-later), confined to this translation unit.
#include "triangulate.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_no_edge_refinement_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <exception>
#include <queue>
#include <unordered_map>

#include "absl/strings/str_cat.h"

namespace primesh::mesh::internal {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using MeshVertexBase = CGAL::Delaunay_mesh_vertex_base_2<Kernel, VertexBase>;
using FaceBase = CGAL::Delaunay_mesh_face_base_2<Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<MeshVertexBase, FaceBase>;
// Exact_predicates_tag: constraints that cross (a loop that touches itself) are split at their
// intersection instead of being refused.
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Criteria = CGAL::Delaunay_mesh_size_criteria_2<Cdt>;
using Mesher = CGAL::Delaunay_mesher_no_edge_refinement_2<Cdt, Criteria>;

// In the domain: faces inside an odd number of loops, found by flooding from the infinite face
// and counting the constraints crossed (CGAL's polygon-with-holes recipe).
double MarkDomain(Cdt& cdt) {
  std::unordered_map<Cdt::Face_handle, int> level;
  for (Cdt::Face_handle f : cdt.all_face_handles()) f->set_in_domain(false);
  std::queue<Cdt::Face_handle> border;
  border.push(cdt.infinite_face());
  level[cdt.infinite_face()] = 0;
  double area = 0.0;
  while (!border.empty()) {
    const Cdt::Face_handle start = border.front();
    border.pop();
    const int nesting = level[start];
    std::queue<Cdt::Face_handle> flood;
    flood.push(start);
    while (!flood.empty()) {
      const Cdt::Face_handle f = flood.front();
      flood.pop();
      if (nesting % 2 == 1 && !cdt.is_infinite(f)) {
        f->set_in_domain(true);
        area += std::abs(Kernel::Compute_area_2()(f->vertex(0)->point(), f->vertex(1)->point(),
                                                  f->vertex(2)->point()));
      }
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle n = f->neighbor(i);
        if (level.count(n)) continue;
        if (cdt.is_constrained({f, i})) {
          level[n] = nesting + 1;
          border.push(n);
        } else {
          level[n] = nesting;
          flood.push(n);
        }
      }
    }
  }
  return area;
}

}  // namespace

absl::StatusOr<Triangulation2> Triangulate(const Domain2& domain, double max_edge,
                                           double min_angle_degrees, int max_points) {
  Triangulation2 out;
  try {
    Cdt cdt;
    std::vector<Cdt::Vertex_handle> handles(domain.points.size());
    for (size_t k = 0; k < domain.points.size(); ++k) {
      handles[k] = cdt.insert(Kernel::Point_2(domain.points[k].x(), domain.points[k].y()));
    }
    for (const std::vector<int>& loop : domain.loops) {
      for (size_t k = 0; k < loop.size(); ++k) {
        const Cdt::Vertex_handle a = handles[loop[k]], b = handles[loop[(k + 1) % loop.size()]];
        if (a != b) cdt.insert_constraint(a, b);
      }
    }
    const double area = MarkDomain(cdt);
    // About area / (0.866 h²) vertices for equilateral triangles of edge h.
    const double wanted = area / (0.866 * max_edge * max_edge);
    if (wanted > max_points) {
      max_edge = std::sqrt(area / (0.866 * max_points));
      out.size_relaxed = true;
    }
    const double sine = std::sin(min_angle_degrees * M_PI / 180.0);
    Mesher mesher(cdt, Criteria(sine * sine, max_edge));
    mesher.init(/*domain_specified=*/true);
    mesher.refine_mesh();

    // Input points first, in input order (refinement leaves new vertices' info unset).
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) v->info() = -1;
    for (size_t k = 0; k < domain.points.size(); ++k) {
      if (handles[k]->info() < 0) {
        handles[k]->info() = static_cast<int>(out.points.size());
        out.points.push_back(domain.points[k]);
      }
      out.input_vertex.push_back(handles[k]->info());
    }
    for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
      if (v->info() >= 0) continue;
      v->info() = static_cast<int>(out.points.size());
      out.points.emplace_back(v->point().x(), v->point().y());
    }
    for (Cdt::Face_handle f : cdt.finite_face_handles()) {
      if (!f->is_in_domain()) continue;
      out.triangles.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
    }
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("CGAL: ", e.what()));
  }
  return out;
}

}  // namespace primesh::mesh::internal
