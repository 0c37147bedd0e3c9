// Draco stays inside this translation unit (and mesh_drc.cc): no Draco header in primesh's API.
#include "primesh/export/mesh_glb.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "absl/strings/str_cat.h"
#include "draco/attributes/point_attribute.h"
#include "draco/compression/draco_compression_options.h"
#include "draco/core/encoder_buffer.h"
#include "draco/io/gltf_encoder.h"
#include "draco/material/material.h"
#include "draco/mesh/mesh.h"
#include "draco/scene/mesh_group.h"
#include "draco/scene/scene.h"
#include "draco/scene/scene_node.h"
#include "draco_bytes.h"
#include "primesh/export/mesh_check.h"
#include "primesh/io/write_file.h"

namespace primesh::exporter {
namespace {

// The faces of one shape with their own, compacted vertices; positions identity-mapped.
// Two points that no face uses, at the corners of the whole mesh's box, give every shape's mesh
// the same bounding box, hence the same quantisation origin and step (Draco quantises over all of
// an attribute's values); the edgebreaker encoder does not encode unused points.
std::unique_ptr<draco::Mesh> ShapeMesh(const mesh::TriangleMesh& mesh,
                                       const std::vector<size_t>& faces, const Eigen::Vector3d& lo,
                                       const Eigen::Vector3d& hi,
                                       const draco::DracoCompressionOptions& compression) {
  auto out = std::make_unique<draco::Mesh>();
  std::map<int32_t, uint32_t> local;
  std::vector<int32_t> vertices;
  out->SetNumFaces(faces.size());
  for (size_t i = 0; i < faces.size(); ++i) {
    draco::Mesh::Face face;
    for (int c = 0; c < 3; ++c) {
      const int32_t v = mesh.faces[faces[i]][c];
      auto [it, inserted] = local.try_emplace(v, static_cast<uint32_t>(vertices.size()));
      if (inserted) vertices.push_back(v);
      face[c] = draco::PointIndex(it->second);
    }
    out->SetFace(draco::FaceIndex(static_cast<uint32_t>(i)), face);
  }
  out->set_num_points(static_cast<uint32_t>(vertices.size() + 2));
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  auto positions = std::make_unique<draco::PointAttribute>(position);
  positions->Reset(vertices.size() + 2);
  for (size_t v = 0; v < vertices.size() + 2; ++v) {
    const Eigen::Vector3f p = (v < vertices.size()    ? mesh.vertices[vertices[v]]
                               : v == vertices.size() ? lo
                                                      : hi)
                                  .cast<float>();
    positions->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(v)), p.data());
  }
  positions->SetIdentityMapping();
  out->AddAttribute(std::move(positions));
  out->SetCompressionEnabled(true);
  out->SetCompressionOptions(compression);
  return out;
}

// A distinct, light colour per primitive (golden-angle hues).
draco::Vector4f Colour(size_t k) {
  const double hue = std::fmod(0.61803398875 * static_cast<double>(k), 1.0) * 6.0;
  const double x = 1.0 - std::abs(std::fmod(hue, 2.0) - 1.0);
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(hue)) {
    case 0:
      r = 1, g = x;
      break;
    case 1:
      r = x, g = 1;
      break;
    case 2:
      g = 1, b = x;
      break;
    case 3:
      g = x, b = 1;
      break;
    case 4:
      r = x, b = 1;
      break;
    default:
      r = 1, b = x;
      break;
  }
  const auto light = [](double c) { return static_cast<float>(0.35 + 0.6 * c); };
  return draco::Vector4f(light(r), light(g), light(b), 1.0f);
}

}  // namespace

absl::StatusOr<std::string> MeshGlb(const mesh::TriangleMesh& mesh, const DracoOptions& options) {
  if (options.position_bits < 1 || options.position_bits > 30) {
    return absl::InvalidArgumentError(
        absl::StrCat("position_bits must be in [1, 30], not ", options.position_bits));
  }
  if (options.compression_level < 0 || options.compression_level > 10) {
    return absl::InvalidArgumentError(
        absl::StrCat("compression_level must be in [0, 10], not ", options.compression_level));
  }
  if (absl::Status s = CheckMeshForExport(mesh); !s.ok()) return s;
  if (mesh.faces.empty()) return absl::InvalidArgumentError("the mesh has no faces");

  // One quantisation for every primitive, so that shared curves decode to the same positions
  // (Draco 1.5.5's glTF encoder fails with SpatialQuantizationOptions::SetGrid).
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const auto& f : mesh.faces) {
    for (int32_t v : f) {
      lo = lo.cwiseMin(mesh.vertices[v]);
      hi = hi.cwiseMax(mesh.vertices[v]);
    }
  }
  draco::DracoCompressionOptions compression;
  compression.compression_level = options.compression_level;
  compression.quantization_position.SetQuantizationBits(options.position_bits);

  std::map<int32_t, std::vector<size_t>> faces_of;  // shape id → its faces, increasing ids
  for (size_t f = 0; f < mesh.faces.size(); ++f) faces_of[mesh.face_primitive[f]].push_back(f);

  draco::Scene scene;
  const draco::MeshGroupIndex group = scene.AddMeshGroup();
  scene.GetMeshGroup(group)->SetName("primesh");
  int material = 0;
  for (const auto& [id, faces] : faces_of) {
    const draco::MeshIndex m = scene.AddMesh(ShapeMesh(mesh, faces, lo, hi, compression));
    draco::Material* mat = scene.GetMaterialLibrary().MutableMaterial(material);
    mat->SetName(absl::StrCat("primitive_", id));
    mat->SetColorFactor(Colour(static_cast<size_t>(id)));
    mat->SetMetallicFactor(0.0f);
    mat->SetRoughnessFactor(0.8f);
    mat->SetDoubleSided(true);
    scene.GetMeshGroup(group)->AddMeshInstance(draco::MeshGroup::MeshInstance(m, material));
    ++material;
  }
  const draco::SceneNodeIndex node = scene.AddNode();
  scene.GetNode(node)->SetName("primesh");
  scene.GetNode(node)->SetMeshGroupIndex(group);
  scene.AddRootNodeIndex(node);

  draco::GltfEncoder encoder;
  draco::EncoderBuffer buffer;
  return internal::DracoBytes(encoder.EncodeToBuffer(scene, &buffer), buffer, "Draco glTF encoder");
}

absl::Status WriteMeshGlb(const std::string& path, const mesh::TriangleMesh& mesh,
                          const DracoOptions& options) {
  absl::StatusOr<std::string> bytes = MeshGlb(mesh, options);
  if (!bytes.ok()) return bytes.status();
  return io::WriteFileAtomically(path, *bytes);
}

}  // namespace primesh::exporter
