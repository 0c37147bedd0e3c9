// Internal to mesh: local repairs that keep the stitched mesh manifold and crack-free where the
// regions' triangulations alone do not.
//
// * Caps. A shared curve is resampled by interpolation, so three consecutive curve points are
//   collinear up to rounding; the constrained triangulation of each side may then keep the
//   near-zero triangle between them (which side depends on the rounding in that side's chart).
//   When both sides keep it, the weld glues two copies of one sliver onto the curve's edges (an
//   edge with four faces). Flipping each cap's long edge inside its own region removes the
//   sliver and leaves the curve's edges to one triangle per side.
// * Flaps. Where a shared curve zig-zags by more than rounding, both sides may keep the same
//   triangle between three of its points; the pair is removed after the weld.
// * Cracks. Where the two sides of a curve were not resampled from the same points (runs that
//   ShareRuns could not pair, corners each side placed on its own, an outline loop along a
//   neighbour), the boundary vertices of one side lie on, or next to, the other side's open
//   edges. Zipping welds open-edge vertices of different regions that nearly coincide and splits
//   an open edge at the other regions' open-edge vertices that lie on it (T-junction repair), so
//   that the two sides end with the same edges.
#ifndef PRIMESH_SRC_MESH_REPAIR_H_
#define PRIMESH_SRC_MESH_REPAIR_H_

#include <array>
#include <cstdint>
#include <vector>

#include "Eigen/Core"
#include "primesh/mesh/mesh.h"

namespace primesh::mesh::internal {

// Flips, within one region's triangles, every triangle whose vertex lies within `ratio` × the
// length of its longest edge from that edge, when the triangle across the edge belongs to the
// region too and the two new triangles keep its orientation. Returns the number of flips.
size_t FlipCaps(const std::vector<Eigen::Vector3d>& vertices,
                std::vector<std::array<int, 3>>& triangles, double ratio = 1e-3);

// Removes every pair of faces of different regions over the same three vertices: a flap that
// both sides of a zig-zagging shared curve claimed (each side's triangulation keeps the triangle
// between three curve points that bulge out of it). Without the pair the curve's chord between
// them is the stitched edge, with one face on each side. Returns the number of faces removed.
size_t RemoveDoubledFaces(TriangleMesh& mesh, std::vector<int>& face_region);

struct ZipStats {
  size_t merged_vertices = 0;  // open-edge vertices welded onto another region's
  size_t split_edges = 0;      // open edges split at other regions' vertices
};

// Zips the open edges (one face) of different regions that lie within `tolerance` (input units)
// of each other, vertex onto vertex, then vertex into edge, until nothing changes. A vertex moves
// at most `tolerance`; an edge is split only at vertices within a quarter of its length of it.
// A zip is refused where it would give an edge a third face, turn a face over, or join two
// regions the other way round from the edges they already share (Orient could then not make
// both sides of the new edge run it in opposite directions).
// Edges of `free_edges` (sorted (lo, hi) pairs: curve edges without a neighbour) are left open;
// the list follows merged vertices. `face_region` stays one per face. Vertices merged away are
// left in place, unreferenced.
ZipStats ZipCracks(TriangleMesh& mesh, std::vector<int>& face_region,
                   std::vector<std::array<int32_t, 2>>& free_edges, double tolerance);

// Leaves every edge at most two faces, where zipping could not: of the regions round such an
// edge, the one whose interior the edge is (two faces) keeps its faces and a region that merely
// ends there (one face) loses its face, so a surface that abuts another mid-face (a T) or
// overshoots the curve they share leaves an open edge (a crack, which the checks count) rather
// than a non-manifold one; where two regions both run through the edge (they cross), the one
// with fewer faces loses its faces there. Returns the number of faces removed.
size_t RemoveNonManifoldFaces(TriangleMesh& mesh, std::vector<int>& face_region);

// The open edges (one face, not on `free_edges`; (lo, hi, face)) with no open edge of another
// region alongside: none within 30° of its direction, overlapping it, within `tolerance` (input
// units) of its line. On a curve, such an edge is one that its points' labels put on a neighbour
// (they lie on both shapes) where the neighbour's surface does not reach: the ground's run along a
// facade straight across a door, where the facade's loop turns up the jambs, or past the facade's
// end. Nothing is there to stitch it to (the caller tells which lie on a curve).
std::vector<std::array<int32_t, 3>> UnmatchedOpenEdges(
    const TriangleMesh& mesh, const std::vector<int>& face_region,
    const std::vector<std::array<int32_t, 2>>& free_edges, double tolerance);

struct SeparateStats {
  size_t cut_edges = 0;       // edges whose two faces ran them the same way, cut open
  size_t split_vertices = 0;  // vertex copies made: one per fan of faces beyond a vertex's first
};

// Leaves the oriented mesh an oriented manifold where orientation alone could not. Two regions
// that cross each other (nearly tangent shapes whose outlines both cover the zone between them)
// leave edges whose two faces run them the same way whichever region is flipped; regions that
// touch at a point leave a vertex round which the faces form several fans. Each such edge is cut
// (its two faces stop sharing it), and each vertex gets a copy at the same position for each fan
// of faces beyond its first, fans parted by cut edges as well. On an edge-manifold mesh that
// parts every cut edge: round a vertex whose faces close into a disc, an even number of edges
// run the wrong way, so a cut never ends inside the surface. Cut edges are open afterwards, and
// are cracks. `free_edges` (sorted (lo, hi) pairs) follows the copies.
SeparateStats SeparateFans(TriangleMesh& mesh, std::vector<std::array<int32_t, 2>>& free_edges);

// Drops the vertices no face uses (welded or zipped away) and renumbers the faces and
// `free_edges` (sorted (lo, hi) pairs, kept sorted).
void CompactVertices(TriangleMesh& mesh, std::vector<std::array<int32_t, 2>>& free_edges);

}  // namespace primesh::mesh::internal

#endif  // PRIMESH_SRC_MESH_REPAIR_H_
