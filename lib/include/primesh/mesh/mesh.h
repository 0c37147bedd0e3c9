// Paper §2.5: one stitched triangle mesh built from the shapes and their optimised curves alone
// (never from the raw points, so the scan's noise does not show in it). Each bounded region of a
// shape — an outer loop with its holes, the band between two loops that wind round a cylinder,
// cone or torus, or the cap between such a loop and a cone's apex or a spindle torus's pole — is
// triangulated in the shape's own 2D chart by a constrained Delaunay triangulation
// with Delaunay refinement (CGAL), the loops as constraints (a loop that noise twisted across
// itself untangled first), and mapped back onto the shape.
// Curve points keep their exact 3D positions, and a run of intersection points two shapes share is
// resampled once for both, so shared edges end with shared vertices; the pieces are welded by
// exact position, open edges of neighbouring regions that nearly meet are zipped (vertices
// welded, edges split at the other side's vertices), and oriented consistently (outward where the
// scene is closed, towards the sensor otherwise); where crossing regions leave edges no flip
// orients, or regions touch at a vertex, the mesh is cut open there and the vertex copied once
// per fan of faces, so that it is always orientable and vertex-manifold. The result is checked
// (manifold, degenerate and self-intersecting triangles, cracks, orientation, watertightness)
// every time.
//
//   PRIMESH_ASSIGN_OR_RETURN(mesh::MeshResult m,
//                            mesh::BuildMesh(detection, curves, mesh::MeshOptions{},
//                                            cloud.viewpoint, context));
//   if (!m.checks.edge_manifold) Warn("non-manifold edges: ", m.checks.non_manifold_edges);
//   for (size_t f = 0; f < m.mesh.faces.size(); ++f) Draw(m.mesh.faces[f],
//   m.mesh.face_primitive[f]);
#ifndef PRIMESH_MESH_MESH_H_
#define PRIMESH_MESH_MESH_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "Eigen/Core"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/core/run_context.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/optimize/optimize.h"

namespace primesh::mesh {

struct MeshOptions {
  // Smallest angle Delaunay refinement aims for, degrees. CGAL's bound with guaranteed
  // termination, 20.7° (aspect bound B = sin² = 0.125). Boundary segments are never split by the
  // refinement (they are shared with the neighbour), so triangles touching a poorly sampled
  // boundary may stay below it.
  double min_angle_degrees = 20.7;
  // Longest edge on a shape, as a fraction of the diagonal of all curves' bounding box. Default
  // 0.05 (flat regions stay coarse; the mesh is meant to be compact).
  double max_edge_fraction = 0.05;
  // Chordal tolerance δ: the largest distance between a triangle and its curved shape, as a
  // fraction of the curves' bounding-box diagonal. On a surface whose smallest radius of
  // curvature is ρ, edges are at most √(8ρδ) long (a chord of length h sags by h²/8ρ).
  // Default 0.001 (1 mm on a 1 m part).
  double chordal_tolerance_fraction = 0.001;
  // Free (unshared) runs of curve points are thinned by Douglas–Peucker to this multiple of δ;
  // shared runs are thinned the same way, once, for both sides. 0 keeps every curve point.
  double curve_simplify_factor = 1.0;
  // A region whose refinement wants more vertices than this is meshed with fewer (the size bound
  // is relaxed) and counted in MeshResult::coarsened_regions. Default 200 000.
  int max_vertices_per_region = 200000;
  // Open edges of different regions closer than this, as a fraction of the curves' bounding-box
  // diagonal, are zipped: vertices welded, edges split at the other side's vertices (where the
  // two sides of a curve were not resampled from the same points). Default 0.005 (five times the
  // default δ); 0 turns zipping off.
  double zip_tolerance_fraction = 0.005;
  // Shape types to mesh; a type left out is skipped with a counted warning.
  bool planes = true, spheres = true, cylinders = true, cones = true, tori = true;

  // kInvalidArgument naming the first field out of range.
  absl::Status Validate() const;
};

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int32_t, 3>> faces;  // counter-clockwise seen from the front
  std::vector<int32_t> face_primitive;        // per face: index into Detection::primitives
};

// The checks run on every mesh. Counts are of offending edges, vertices or triangles.
struct MeshChecks {
  size_t boundary_edges = 0;         // edges with one face
  size_t non_manifold_edges = 0;     // edges with three or more faces
  size_t non_manifold_vertices = 0;  // vertices whose faces form more than one fan
  size_t degenerate_faces = 0;       // repeated vertex, or area below 1e-12 × diagonal²
  // Pairs of triangles that share no vertex position and intersect: cross, or overlap in one
  // plane.
  size_t self_intersections = 0;
  size_t inconsistent_edges = 0;  // edges whose two faces run them the same way
  size_t crack_edges = 0;         // boundary edges of a shape that end on a curve with a neighbour
  size_t components = 0;
  bool edge_manifold = false;
  bool vertex_manifold = false;
  bool consistently_oriented = false;
  bool closed = false;      // no boundary edges
  bool watertight = false;  // closed, manifold, consistently oriented, no self-intersections
  bool self_intersection_checked = false;  // false when the bounded check gave up
};

struct MeshResult {
  TriangleMesh mesh;
  MeshChecks checks;
  size_t regions = 0;            // regions meshed
  size_t skipped_regions = 0;    // regions that could not be meshed (see warnings)
  size_t coarsened_regions = 0;  // regions whose size bound was relaxed
  std::vector<std::string> warnings;
  size_t removed_faces = 0;    // faces removed where two regions claimed the same triangle
  size_t zipped_vertices = 0;  // open-edge vertices welded onto another region's
  size_t split_edges = 0;      // open edges split at another region's vertices
  // Faces removed to leave no edge with three or more (where a region abuts another mid-face,
  // overshoots their shared curve or crosses it); their edges stay open and count as cracks.
  size_t non_manifold_removed = 0;
  // Where regions cross or touch at a point, so that no flip of either orients both (see
  // MeshChecks): edges whose two faces ran them the same way, cut open (they count as cracks),
  // and vertex copies made so that the faces round every vertex form one fan.
  size_t cut_edges = 0;
  size_t split_vertices = 0;
  double chordal_tolerance = 0;  // δ used, input units
  double max_edge = 0;           // longest edge allowed on a flat region, input units
};

// kInvalidArgument for bad options or curves naming primitives that do not exist; kCancelled /
// kDeadlineExceeded from the context. Regions that cannot be meshed are skipped and counted, not
// errors. `viewpoint` (the scanner's position, if known) orients open meshes towards it.
// Progress: stage "mesh".
absl::StatusOr<MeshResult> BuildMesh(const detect::Detection& detection,
                                     const optimize::OptimizedCurves& curves,
                                     const MeshOptions& options,
                                     const std::optional<cloud::Viewpoint>& viewpoint,
                                     RunContext& context);

// The checks of MeshChecks. `free_boundary` tells whether the undirected edge (a, b) lies on a
// curve without a neighbour (such boundary edges are not cracks); null counts none as cracks.
// The self-intersection test bins triangles into a uniform grid and gives up (leaving
// self_intersection_checked false) beyond `max_pair_tests` triangle pairs.
MeshChecks CheckMesh(const TriangleMesh& mesh,
                     const std::vector<std::array<int32_t, 2>>* free_boundary_edges = nullptr,
                     size_t max_pair_tests = 50'000'000);

}  // namespace primesh::mesh

#endif  // PRIMESH_MESH_MESH_H_
