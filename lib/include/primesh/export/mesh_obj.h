// mesh.obj of `primesh reconstruct --format obj`: Wavefront OBJ text, `v x y z` per vertex (input
// units, shortest round-trip decimals), then the faces as `f a b c` (1-based, counter-clockwise
// seen from the front), in groups `g primitive_<id>` of consecutive faces of one shape (<id> as
// in primitives.json). No normals, texture coordinates or materials.
//
//   PRIMESH_RETURN_IF_ERROR(exporter::WriteMeshObj("out/mesh.obj", result.mesh));
#ifndef PRIMESH_EXPORT_MESH_OBJ_H_
#define PRIMESH_EXPORT_MESH_OBJ_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/mesh/mesh.h"

namespace primesh::exporter {

// The file's text. kInvalidArgument as for MeshPly.
absl::StatusOr<std::string> MeshObj(const mesh::TriangleMesh& mesh);

// Writes MeshObj to `path` (a temporary file renamed into place).
absl::Status WriteMeshObj(const std::string& path, const mesh::TriangleMesh& mesh);

}  // namespace primesh::exporter

#endif  // PRIMESH_EXPORT_MESH_OBJ_H_
