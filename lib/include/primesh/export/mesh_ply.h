// mesh.ply of `primesh reconstruct`: the stitched mesh as binary little-endian PLY 1.0 with two
// elements, in this order:
//   element vertex N   property float x, float y, float z            (input units)
//   element face F     property list uchar int vertex_indices       (three per face, 0-based,
//                                                                    counter-clockwise seen from
//                                                                    the front)
//                      property int primitive                        (the shape's id in
//                                                                    primitives.json)
// Vertices are shared between the faces of neighbouring shapes (the mesh is welded).
//
//   PRIMESH_RETURN_IF_ERROR(exporter::WriteMeshPly("out/mesh.ply", result.mesh));
#ifndef PRIMESH_EXPORT_MESH_PLY_H_
#define PRIMESH_EXPORT_MESH_PLY_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/mesh/mesh.h"

namespace primesh::exporter {

// The file's bytes. kInvalidArgument when a face names a vertex that does not exist or
// face_primitive does not have one entry per face.
absl::StatusOr<std::string> MeshPly(const mesh::TriangleMesh& mesh);

// Writes MeshPly to `path` (a temporary file renamed into place; errors as
// io::WriteFileAtomically).
absl::Status WriteMeshPly(const std::string& path, const mesh::TriangleMesh& mesh);

}  // namespace primesh::exporter

#endif  // PRIMESH_EXPORT_MESH_PLY_H_
