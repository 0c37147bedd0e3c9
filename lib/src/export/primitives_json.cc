#include "primesh/export/primitives_json.h"

#include "nlohmann/json.hpp"
#include "primesh/io/write_file.h"

namespace primesh::exporter {
namespace {

nlohmann::ordered_json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

void AddParameters(const detect::Shape& shape, nlohmann::ordered_json& j) {
  std::visit(
      [&](const auto& s) {
        using T = std::decay_t<decltype(s)>;
        if constexpr (std::is_same_v<T, detect::Plane>) {
          j["normal"] = Vec(s.normal);
          j["d"] = s.d;
        } else if constexpr (std::is_same_v<T, detect::Sphere>) {
          j["center"] = Vec(s.center);
          j["radius"] = s.radius;
        } else if constexpr (std::is_same_v<T, detect::Cylinder>) {
          j["axis_point"] = Vec(s.axis_point);
          j["axis"] = Vec(s.axis);
          j["radius"] = s.radius;
        } else if constexpr (std::is_same_v<T, detect::Cone>) {
          j["apex"] = Vec(s.apex);
          j["axis"] = Vec(s.axis);
          j["half_angle"] = s.half_angle;
        } else {
          j["center"] = Vec(s.center);
          j["axis"] = Vec(s.axis);
          j["major_radius"] = s.major_radius;
          j["minor_radius"] = s.minor_radius;
        }
      },
      shape);
}

}  // namespace

std::string PrimitivesJson(const std::vector<detect::Primitive>& primitives) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (size_t i = 0; i < primitives.size(); ++i) {
    const detect::Primitive& p = primitives[i];
    nlohmann::ordered_json j;
    j["id"] = i;
    j["type"] = std::string(detect::ShapeTypeName(detect::TypeOf(p.shape)));
    j["point_count"] = p.point_count;
    j["rms"] = p.rms;
    AddParameters(p.shape, j);
    list.push_back(std::move(j));
  }
  nlohmann::ordered_json root;
  root["primitives"] = std::move(list);
  return root.dump(2) + "\n";
}

absl::Status WritePrimitivesJson(const std::string& path,
                                 const std::vector<detect::Primitive>& primitives) {
  return io::WriteFileAtomically(path, PrimitivesJson(primitives));
}

}  // namespace primesh::exporter
