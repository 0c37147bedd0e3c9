// Draco stays inside this translation unit (and mesh_glb.cc): no Draco header in primesh's API.
#include "primesh/export/mesh_drc.h"

#include <algorithm>
#include <memory>
#include <unordered_map>
#include <vector>

#include "absl/strings/str_cat.h"
#include "draco/attributes/point_attribute.h"
#include "draco/compression/encode.h"
#include "draco/core/encoder_buffer.h"
#include "draco/mesh/mesh.h"
#include "draco/metadata/geometry_metadata.h"
#include "draco_bytes.h"
#include "primesh/export/mesh_check.h"
#include "primesh/io/write_file.h"

namespace primesh::exporter {
namespace {

absl::Status ValidateDracoOptions(const DracoOptions& options) {
  if (options.position_bits < 1 || options.position_bits > 30) {
    return absl::InvalidArgumentError(
        absl::StrCat("position_bits must be in [1, 30], not ", options.position_bits));
  }
  if (options.compression_level < 0 || options.compression_level > 10) {
    return absl::InvalidArgumentError(
        absl::StrCat("compression_level must be in [0, 10], not ", options.compression_level));
  }
  return absl::OkStatus();
}

// One Draco point per (vertex, primitive) pair; positions one value per vertex, primitive ids one
// value per distinct id, both mapped explicitly.
std::unique_ptr<draco::Mesh> ToDraco(const mesh::TriangleMesh& mesh) {
  auto out = std::make_unique<draco::Mesh>();
  std::vector<uint32_t> ids(mesh.face_primitive.begin(), mesh.face_primitive.end());
  std::sort(ids.begin(), ids.end());
  ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
  std::unordered_map<uint32_t, uint32_t> id_value;
  for (size_t i = 0; i < ids.size(); ++i) id_value[ids[i]] = static_cast<uint32_t>(i);

  std::unordered_map<uint64_t, uint32_t> point_of;  // (vertex << 32 | id value) → point
  std::vector<uint32_t> point_vertex, point_id_value;
  out->SetNumFaces(mesh.faces.size());
  for (size_t f = 0; f < mesh.faces.size(); ++f) {
    const uint32_t value = id_value[static_cast<uint32_t>(mesh.face_primitive[f])];
    draco::Mesh::Face face;
    for (int c = 0; c < 3; ++c) {
      const uint32_t v = static_cast<uint32_t>(mesh.faces[f][c]);
      const uint64_t key = (static_cast<uint64_t>(v) << 32) | value;
      auto [it, inserted] = point_of.try_emplace(key, static_cast<uint32_t>(point_vertex.size()));
      if (inserted) {
        point_vertex.push_back(v);
        point_id_value.push_back(value);
      }
      face[c] = draco::PointIndex(it->second);
    }
    out->SetFace(draco::FaceIndex(static_cast<uint32_t>(f)), face);
  }
  out->set_num_points(static_cast<uint32_t>(point_vertex.size()));

  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  auto positions = std::make_unique<draco::PointAttribute>(position);
  positions->Reset(mesh.vertices.size());
  for (size_t v = 0; v < mesh.vertices.size(); ++v) {
    const Eigen::Vector3f p = mesh.vertices[v].cast<float>();
    positions->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(v)), p.data());
  }
  positions->SetExplicitMapping(point_vertex.size());
  for (size_t p = 0; p < point_vertex.size(); ++p) {
    positions->SetPointMapEntry(draco::PointIndex(static_cast<uint32_t>(p)),
                                draco::AttributeValueIndex(point_vertex[p]));
  }
  out->AddAttribute(std::move(positions));

  draco::GeometryAttribute generic;
  generic.Init(draco::GeometryAttribute::GENERIC, nullptr, 1, draco::DT_UINT32, false,
               sizeof(uint32_t), 0);
  auto primitive = std::make_unique<draco::PointAttribute>(generic);
  primitive->Reset(ids.size());
  for (size_t i = 0; i < ids.size(); ++i) {
    primitive->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), &ids[i]);
  }
  primitive->SetExplicitMapping(point_id_value.size());
  for (size_t p = 0; p < point_id_value.size(); ++p) {
    primitive->SetPointMapEntry(draco::PointIndex(static_cast<uint32_t>(p)),
                                draco::AttributeValueIndex(point_id_value[p]));
  }
  const int primitive_att = out->AddAttribute(std::move(primitive));
  auto metadata = std::make_unique<draco::AttributeMetadata>();
  metadata->AddEntryString("name", kDracoPrimitiveIdName);
  out->AddAttributeMetadata(primitive_att, std::move(metadata));
  return out;
}

}  // namespace

absl::StatusOr<std::string> MeshDrc(const mesh::TriangleMesh& mesh, const DracoOptions& options) {
  if (absl::Status s = ValidateDracoOptions(options); !s.ok()) return s;
  if (absl::Status s = CheckMeshForExport(mesh); !s.ok()) return s;
  if (mesh.faces.empty()) return absl::InvalidArgumentError("the mesh has no faces");
  const std::unique_ptr<draco::Mesh> draco_mesh = ToDraco(mesh);
  draco::Encoder encoder;
  encoder.SetAttributeQuantization(draco::GeometryAttribute::POSITION, options.position_bits);
  const int speed = 10 - options.compression_level;
  encoder.SetSpeedOptions(speed, speed);
  draco::EncoderBuffer buffer;
  return internal::DracoBytes(encoder.EncodeMeshToBuffer(*draco_mesh, &buffer), buffer, "Draco");
}

absl::Status WriteMeshDrc(const std::string& path, const mesh::TriangleMesh& mesh,
                          const DracoOptions& options) {
  absl::StatusOr<std::string> bytes = MeshDrc(mesh, options);
  if (!bytes.ok()) return bytes.status();
  return io::WriteFileAtomically(path, *bytes);
}

}  // namespace primesh::exporter
