// The precondition every mesh writer checks before it writes: faces name existing vertices and
// there is one primitive id per face.
#ifndef PRIMESH_EXPORT_MESH_CHECK_H_
#define PRIMESH_EXPORT_MESH_CHECK_H_

#include "absl/status/status.h"
#include "primesh/mesh/mesh.h"

namespace primesh::exporter {

// kInvalidArgument naming the first face with a vertex index out of range or a negative
// primitive, or the size mismatch of face_primitive.
absl::Status CheckMeshForExport(const mesh::TriangleMesh& mesh);

}  // namespace primesh::exporter

#endif  // PRIMESH_EXPORT_MESH_CHECK_H_
