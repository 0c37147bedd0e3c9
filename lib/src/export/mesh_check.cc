#include "primesh/export/mesh_check.h"

#include "absl/strings/str_cat.h"

namespace primesh::exporter {

absl::Status CheckMeshForExport(const mesh::TriangleMesh& mesh) {
  if (mesh.face_primitive.size() != mesh.faces.size()) {
    return absl::InvalidArgumentError(absl::StrCat("the mesh has ", mesh.faces.size(),
                                                   " faces but ", mesh.face_primitive.size(),
                                                   " primitive ids"));
  }
  const int64_t n = static_cast<int64_t>(mesh.vertices.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    for (int32_t v : mesh.faces[f]) {
      if (v < 0 || v >= n) {
        return absl::InvalidArgumentError(absl::StrCat("face ", f, " names vertex ", v, " of ", n));
      }
    }
    if (mesh.face_primitive[f] < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("face ", f, " has primitive ", mesh.face_primitive[f]));
    }
  }
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    if (!mesh.vertices[v].allFinite()) {
      return absl::InvalidArgumentError(absl::StrCat("vertex ", v, " is not finite"));
    }
  }
  return absl::OkStatus();
}

}  // namespace primesh::exporter
