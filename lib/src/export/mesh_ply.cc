#include "primesh/export/mesh_ply.h"

#include <bit>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "primesh/export/mesh_check.h"
#include "primesh/io/write_file.h"

namespace primesh::exporter {
namespace {

static_assert(std::endian::native == std::endian::little, "the PLY writer assumes little endian");

template <typename T>
void Append(std::string& out, T value) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &value, sizeof(T));
  out.append(bytes, sizeof(T));
}

}  // namespace

absl::StatusOr<std::string> MeshPly(const mesh::TriangleMesh& mesh) {
  if (absl::Status s = CheckMeshForExport(mesh); !s.ok()) return s;
  std::string out = absl::StrCat(
      "ply\nformat binary_little_endian 1.0\ncomment primesh mesh\nelement vertex ",
      mesh.vertices.size(), "\nproperty float x\nproperty float y\nproperty float z\nelement face ",
      mesh.faces.size(),
      "\nproperty list uchar int vertex_indices\nproperty int primitive\nend_header\n");
  out.reserve(out.size() + mesh.vertices.size() * 12 + mesh.faces.size() * 17);
  for (const Eigen::Vector3d& v : mesh.vertices) {
    for (int k = 0; k < 3; ++k) Append(out, static_cast<float>(v[k]));
  }
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    Append(out, static_cast<uint8_t>(3));
    for (int32_t v : mesh.faces[f]) Append(out, v);
    Append(out, mesh.face_primitive[f]);
  }
  return out;
}

absl::Status WriteMeshPly(const std::string& path, const mesh::TriangleMesh& mesh) {
  absl::StatusOr<std::string> bytes = MeshPly(mesh);
  if (!bytes.ok()) return bytes.status();
  return io::WriteFileAtomically(path, *bytes);
}

}  // namespace primesh::exporter
