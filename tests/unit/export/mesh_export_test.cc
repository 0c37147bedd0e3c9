// The mesh writers on a small welded mesh whose shapes share vertices: mesh.ply's exact layout,
// mesh.drc decoded by Draco (positions within the quantisation step, primitive ids exact),
// mesh.glb's GLB structure and its decoding by Draco's glTF decoder, mesh.obj's groups.
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "draco/compression/decode.h"
#include "draco/core/decoder_buffer.h"
#include "draco/io/scene_io.h"
#include "draco/mesh/mesh.h"
#include "draco/scene/scene.h"
#include "draco/scene/scene_utils.h"
#include "gtest/gtest.h"
#include "nlohmann/json.hpp"
#include "primesh/export/mesh_drc.h"
#include "primesh/export/mesh_glb.h"
#include "primesh/export/mesh_obj.h"
#include "primesh/export/mesh_ply.h"

namespace primesh::exporter {
namespace {

// The six faces of an axis-aligned box (2 × 1 × 0.5 at (10, 20, 30)), each an n × n grid of
// squares split in two; the faces share their edge vertices; face k has primitive id 3k + 1.
mesh::TriangleMesh Box(int n = 4) {
  mesh::TriangleMesh m;
  const Eigen::Vector3d lo(10, 20, 30), size(2, 1, 0.5);
  std::map<std::array<int, 3>, int32_t> index;  // lattice point → vertex
  auto vertex = [&](const std::array<int, 3>& q) {
    auto [it, inserted] = index.try_emplace(q, static_cast<int32_t>(m.vertices.size()));
    if (inserted) {
      m.vertices.push_back(lo + Eigen::Vector3d(q[0], q[1], q[2]).cwiseProduct(size) / n);
    }
    return it->second;
  };
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < n; ++i) {
        for (int j = 0; j < n; ++j) {
          std::array<int32_t, 4> c;
          for (int k = 0; k < 4; ++k) {
            std::array<int, 3> q;
            q[axis] = side * n;
            q[u] = i + (k == 1 || k == 2);
            q[v] = j + (k >= 2);
            c[k] = vertex(q);
          }
          const int32_t id = 3 * (2 * axis + side) + 1;
          if (side == 1) {
            m.faces.push_back({c[0], c[1], c[2]});
            m.faces.push_back({c[0], c[2], c[3]});
          } else {
            m.faces.push_back({c[0], c[2], c[1]});
            m.faces.push_back({c[0], c[3], c[2]});
          }
          m.face_primitive.push_back(id);
          m.face_primitive.push_back(id);
        }
      }
    }
  }
  return m;
}

TEST(MeshPlyTest, HasTheDocumentedBinaryLayout) {
  const mesh::TriangleMesh m = Box(2);
  absl::StatusOr<std::string> ply = MeshPly(m);
  ASSERT_TRUE(ply.ok()) << ply.status();
  const std::string header =
      "ply\nformat binary_little_endian 1.0\ncomment primesh mesh\nelement vertex " +
      std::to_string(m.vertices.size()) +
      "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
      std::to_string(m.faces.size()) +
      "\nproperty list uchar int vertex_indices\nproperty int primitive\nend_header\n";
  ASSERT_EQ(ply->substr(0, header.size()), header);
  ASSERT_EQ(ply->size(), header.size() + 12 * m.vertices.size() + 17 * m.faces.size());
  const char* body = ply->data() + header.size();
  float x[3];
  std::memcpy(x, body + 12 * 5, sizeof(x));
  EXPECT_EQ(x[0], static_cast<float>(m.vertices[5].x()));
  EXPECT_EQ(x[2], static_cast<float>(m.vertices[5].z()));
  const char* face = body + 12 * m.vertices.size() + 17 * 7;
  EXPECT_EQ(face[0], 3);
  int32_t v[4];
  std::memcpy(v, face + 1, sizeof(v));
  EXPECT_EQ(v[0], m.faces[7][0]);
  EXPECT_EQ(v[2], m.faces[7][2]);
  EXPECT_EQ(v[3], m.face_primitive[7]);
}

TEST(MeshPlyTest, RejectsFacesNamingMissingVertices) {
  mesh::TriangleMesh m = Box(1);
  m.faces[3][1] = 1000;
  EXPECT_EQ(MeshPly(m).status().code(), absl::StatusCode::kInvalidArgument);
  m = Box(1);
  m.face_primitive.pop_back();
  EXPECT_EQ(MeshDrc(m, {}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MeshGlb(m, {}).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MeshObj(m).status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MeshDrc(Box(1), {.position_bits = 31}).status().code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MeshGlb(mesh::TriangleMesh{}, {}).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(MeshObjTest, GroupsFacesByPrimitive) {
  absl::StatusOr<std::string> obj = MeshObj(Box(1));
  ASSERT_TRUE(obj.ok());
  EXPECT_NE(obj->find("\nv 10 20 30\n"), std::string::npos) << *obj;
  EXPECT_NE(obj->find("\ng primitive_16\nf "), std::string::npos);
}

// Every original face matched by one decoded face: same corners (within `tolerance`, any
// rotation) and the same primitive id.
void ExpectSameFaces(const mesh::TriangleMesh& m,
                     const std::vector<std::array<Eigen::Vector3d, 3>>& corners,
                     const std::vector<uint32_t>& ids, double tolerance) {
  ASSERT_EQ(corners.size(), m.faces.size());
  std::vector<bool> used(m.faces.size(), false);
  for (size_t d = 0; d < corners.size(); ++d) {
    bool found = false;
    for (size_t f = 0; f < m.faces.size() && !found; ++f) {
      if (used[f]) continue;
      for (int r = 0; r < 3 && !found; ++r) {
        bool same = true;
        for (int c = 0; c < 3; ++c) {
          const Eigen::Vector3d diff = corners[d][c] - m.vertices[m.faces[f][(c + r) % 3]];
          same = same && diff.cwiseAbs().maxCoeff() <= tolerance;
        }
        if (same) {
          found = true;
          used[f] = true;
          EXPECT_EQ(ids[d], static_cast<uint32_t>(m.face_primitive[f])) << "face " << f;
        }
      }
    }
    EXPECT_TRUE(found) << "decoded face " << d << " matches no face";
  }
}

TEST(MeshDrcTest, DecodesWithinTheQuantisationStepAndExactIds) {
  const mesh::TriangleMesh m = Box(6);
  for (int bits : {14, 10}) {
    absl::StatusOr<std::string> drc = MeshDrc(m, {.position_bits = bits});
    ASSERT_TRUE(drc.ok()) << drc.status();
    draco::DecoderBuffer buffer;
    buffer.Init(drc->data(), drc->size());
    draco::Decoder decoder;
    auto decoded = decoder.DecodeMeshFromBuffer(&buffer);
    ASSERT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
    const draco::Mesh& d = *decoded.value();
    ASSERT_EQ(d.num_faces(), m.faces.size());
    const draco::AttributeMetadata* md =
        d.GetAttributeMetadataByStringEntry("name", kDracoPrimitiveIdName);
    ASSERT_NE(md, nullptr);
    const draco::PointAttribute* id_att = d.GetAttributeByUniqueId(md->att_unique_id());
    ASSERT_NE(id_att, nullptr);
    EXPECT_EQ(id_att->attribute_type(), draco::GeometryAttribute::GENERIC);
    EXPECT_EQ(id_att->data_type(), draco::DT_UINT32);
    const draco::PointAttribute* pos = d.GetNamedAttribute(draco::GeometryAttribute::POSITION);
    ASSERT_NE(pos, nullptr);
    std::vector<std::array<Eigen::Vector3d, 3>> corners;
    std::vector<uint32_t> ids;
    for (draco::FaceIndex f(0); f < d.num_faces(); ++f) {
      std::array<Eigen::Vector3d, 3> c;
      uint32_t id[3];
      for (int k = 0; k < 3; ++k) {
        float p[3];
        pos->GetMappedValue(d.face(f)[k], p);
        c[k] = Eigen::Vector3d(p[0], p[1], p[2]);
        id_att->GetMappedValue(d.face(f)[k], &id[k]);
      }
      EXPECT_EQ(id[0], id[1]);
      EXPECT_EQ(id[0], id[2]);
      corners.push_back(c);
      ids.push_back(id[0]);
    }
    const double step = 2.0 / (std::ldexp(1.0, bits) - 1);  // the box's largest side is 2
    ExpectSameFaces(m, corners, ids, step);
  }
}

TEST(MeshGlbTest, IsGltf2WithOneDracoPrimitivePerShape) {
  const mesh::TriangleMesh m = Box(3);
  absl::StatusOr<std::string> glb = MeshGlb(m, {});
  ASSERT_TRUE(glb.ok()) << glb.status();
  const std::string& b = *glb;
  ASSERT_GE(b.size(), 20u);
  uint32_t header[5];
  std::memcpy(header, b.data(), sizeof(header));
  EXPECT_EQ(b.substr(0, 4), "glTF");
  EXPECT_EQ(header[1], 2u);
  EXPECT_EQ(header[2], b.size());
  EXPECT_EQ(b.substr(16, 4), "JSON");
  const uint32_t json_length = header[3];
  ASSERT_EQ(json_length % 4, 0u);
  const nlohmann::json j = nlohmann::json::parse(b.substr(20, json_length));
  EXPECT_EQ(j["asset"]["version"], "2.0");
  const auto has = [&](const char* list) {
    for (const auto& e : j[list]) {
      if (e == "KHR_draco_mesh_compression") return true;
    }
    return false;
  };
  EXPECT_TRUE(has("extensionsUsed"));
  EXPECT_TRUE(has("extensionsRequired"));
  ASSERT_EQ(j["meshes"].size(), 1u);
  ASSERT_EQ(j["meshes"][0]["primitives"].size(), 6u);
  std::set<std::string> materials;
  for (const auto& p : j["meshes"][0]["primitives"]) {
    EXPECT_TRUE(p["extensions"].contains("KHR_draco_mesh_compression"));
    EXPECT_TRUE(p["attributes"].contains("POSITION"));
    materials.insert(j["materials"][p.value("material", 0)]["name"].get<std::string>());
  }
  EXPECT_EQ(materials, (std::set<std::string>{"primitive_1", "primitive_4", "primitive_7",
                                              "primitive_10", "primitive_13", "primitive_16"}));
  const size_t bin = 20 + json_length;
  ASSERT_GE(b.size(), bin + 8);
  uint32_t bin_length;
  std::memcpy(&bin_length, b.data() + bin, 4);
  EXPECT_EQ(b.substr(bin + 4, 4), std::string("BIN\0", 4));
  EXPECT_EQ(bin + 8 + bin_length, b.size());

  const std::string path = (std::filesystem::path(::testing::TempDir()) / "box.glb").string();
  std::ofstream(path, std::ios::binary) << b;
  auto scene = draco::ReadSceneFromFile(path);
  ASSERT_TRUE(scene.ok()) << scene.status().error_msg_string();
  EXPECT_EQ(scene.value()->NumMeshes(), 6);
  const draco::Scene& decoded = *scene.value();
  EXPECT_EQ(draco::SceneUtils::NumFacesOnBaseMeshes(decoded), static_cast<int>(m.faces.size()));
  // Vertices shared by two shapes decode to the very same position in both primitives.
  const double step = 2.0 / ((1 << 14) - 1);
  std::vector<std::set<std::array<float, 3>>> decoded_at(m.vertices.size());
  for (draco::MeshIndex i(0); i < decoded.NumMeshes(); ++i) {
    const draco::Mesh& dm = decoded.GetMesh(i);
    const draco::PointAttribute* pos = dm.GetNamedAttribute(draco::GeometryAttribute::POSITION);
    ASSERT_NE(pos, nullptr);
    for (draco::FaceIndex f(0); f < dm.num_faces(); ++f) {
      for (int k = 0; k < 3; ++k) {
        std::array<float, 3> p;
        pos->GetMappedValue(dm.face(f)[k], p.data());
        for (size_t v = 0; v < m.vertices.size(); ++v) {
          if ((Eigen::Vector3d(p[0], p[1], p[2]) - m.vertices[v]).cwiseAbs().maxCoeff() <= step) {
            decoded_at[v].insert(p);
          }
        }
      }
    }
  }
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    EXPECT_EQ(decoded_at[v].size(), 1u) << "vertex " << v;
  }
}

}  // namespace
}  // namespace primesh::exporter
