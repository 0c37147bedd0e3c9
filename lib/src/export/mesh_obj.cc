#include "primesh/export/mesh_obj.h"

#include <charconv>

#include "absl/strings/str_cat.h"
#include "primesh/export/mesh_check.h"
#include "primesh/io/write_file.h"

namespace primesh::exporter {
namespace {

void AppendNumber(std::string& out, double x) {
  char buffer[32];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof(buffer), x);
  out.append(buffer, r.ptr);
}

}  // namespace

absl::StatusOr<std::string> MeshObj(const mesh::TriangleMesh& mesh) {
  if (absl::Status s = CheckMeshForExport(mesh); !s.ok()) return s;
  std::string out = absl::StrCat("# primesh mesh: ", mesh.vertices.size(), " vertices, ",
                                 mesh.faces.size(), " faces\n");
  for (const Eigen::Vector3d& v : mesh.vertices) {
    out += "v";
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      AppendNumber(out, v[k]);
    }
    out += '\n';
  }
  int32_t group = -1;
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    if (mesh.face_primitive[f] != group) {
      group = mesh.face_primitive[f];
      absl::StrAppend(&out, "g primitive_", group, "\n");
    }
    const auto& t = mesh.faces[f];
    absl::StrAppend(&out, "f ", t[0] + 1, " ", t[1] + 1, " ", t[2] + 1, "\n");
  }
  return out;
}

absl::Status WriteMeshObj(const std::string& path, const mesh::TriangleMesh& mesh) {
  absl::StatusOr<std::string> text = MeshObj(mesh);
  if (!text.ok()) return text.status();
  return io::WriteFileAtomically(path, *text);
}

}  // namespace primesh::exporter
