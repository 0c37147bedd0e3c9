// mesh.drc of `primesh reconstruct`: the mesh as one Draco (1.5) bitstream, edgebreaker
// connectivity, with two attributes:
//   POSITION  float ×3, quantised to `position_bits` bits (default 14) over the mesh's bounding
//             box: with R the box's largest side, the step is R / (2^bits − 1) and every decoded
//             coordinate is within half a step of the written one (R / 32 766 at 14 bits,
//             0.03 mm on a 1 m scene).
//   GENERIC   uint32 ×1, not quantised (lossless): the face's shape id as in primitives.json;
//             its attribute metadata has the entry `name` = "primitive_id".
// Draco attributes live on points (corners), not faces. A vertex on a curve that two shapes share
// is therefore written as one point per shape: both points map to the same position value (the
// position attribute has one value per mesh vertex, mapped explicitly), only their primitive
// values differ. All three corners of a face carry its primitive id, so a decoder reads a face's
// id from any of its corners; the edgebreaker encoder treats the duplicated points as an
// attribute seam, so the connectivity stays welded along shared curves.
//
//   PRIMESH_RETURN_IF_ERROR(exporter::WriteMeshDrc("out/mesh.drc", result.mesh, {}));
#ifndef PRIMESH_EXPORT_MESH_DRC_H_
#define PRIMESH_EXPORT_MESH_DRC_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/mesh/mesh.h"

namespace primesh::exporter {

inline constexpr char kDracoPrimitiveIdName[] = "primitive_id";

struct DracoOptions {
  int position_bits = 14;     // [1, 30]
  int compression_level = 7;  // Draco's speed options are 10 − level; [0, 10]
};

// The encoded bytes. kInvalidArgument for options out of range or a mesh that fails
// CheckMeshForExport; kInternal when Draco refuses the mesh (its message attached).
absl::StatusOr<std::string> MeshDrc(const mesh::TriangleMesh& mesh, const DracoOptions& options);

// Writes MeshDrc to `path` (a temporary file renamed into place).
absl::Status WriteMeshDrc(const std::string& path, const mesh::TriangleMesh& mesh,
                          const DracoOptions& options);

}  // namespace primesh::exporter

#endif  // PRIMESH_EXPORT_MESH_DRC_H_
