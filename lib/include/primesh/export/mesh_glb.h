// mesh.glb of `primesh reconstruct`: glTF 2.0 binary (GLB) written by Draco's own glTF encoder,
// geometry compressed with KHR_draco_mesh_compression (listed in extensionsUsed and
// extensionsRequired), so it opens in three.js (with its DRACOLoader) and Blender.
//   - one scene, one node "primesh", one glTF mesh "primesh";
//   - one mesh primitive per shape that has faces, in increasing shape id, each with its own
//     material named "primitive_<id>" (<id> as in primitives.json) with a distinct base colour;
//     each primitive has its own vertices, so vertices on a curve two shapes share appear once in
//     each of their primitives;
//   - positions quantised to `position_bits` with the same origin and step for every primitive
//     (step: the whole mesh's largest bounding-box side / (2^position_bits − 1)), so that a vertex
//     two primitives share decodes to the very same position in both: no cracks open between
//     them. (Draco quantises each primitive over its own box; every primitive therefore carries
//     two unused points at the corners of the whole box, which the encoder drops, and each
//     POSITION accessor's min/max is the whole mesh's box, a valid but loose bound. Draco 1.5.5's
//     glTF encoder fails with its grid quantisation, the direct way to the same result.)
//
//   PRIMESH_RETURN_IF_ERROR(exporter::WriteMeshGlb("out/mesh.glb", result.mesh, {}));
#ifndef PRIMESH_EXPORT_MESH_GLB_H_
#define PRIMESH_EXPORT_MESH_GLB_H_

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/export/mesh_drc.h"
#include "primesh/mesh/mesh.h"

namespace primesh::exporter {

// The GLB bytes. kInvalidArgument as for MeshDrc (an empty mesh too: glTF has no empty
// primitive); kInternal when Draco's encoder fails.
absl::StatusOr<std::string> MeshGlb(const mesh::TriangleMesh& mesh, const DracoOptions& options);

// Writes MeshGlb to `path` (a temporary file renamed into place).
absl::Status WriteMeshGlb(const std::string& path, const mesh::TriangleMesh& mesh,
                          const DracoOptions& options);

}  // namespace primesh::exporter

#endif  // PRIMESH_EXPORT_MESH_GLB_H_
