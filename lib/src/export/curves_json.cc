#include "primesh/export/curves_json.h"

#include "nlohmann/json.hpp"
#include "primesh/io/write_file.h"

namespace primesh::exporter {

std::string CurvesJson(const std::vector<optimize::Curve>& curves) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (size_t id = 0; id < curves.size(); ++id) {
    const optimize::Curve& c = curves[id];
    nlohmann::ordered_json points = nlohmann::ordered_json::array();
    nlohmann::ordered_json kinds = nlohmann::ordered_json::array();
    nlohmann::ordered_json adjacent = nlohmann::ordered_json::array();
    for (size_t k = 0; k < c.points.size(); ++k) {
      points.push_back({c.points[k].x(), c.points[k].y(), c.points[k].z()});
      kinds.push_back(optimize::PointKindName(c.kinds[k]));
      adjacent.push_back(c.adjacent[k]);
    }
    list.push_back({{"id", id},
                    {"primitive", c.primitive},
                    {"closed", true},
                    {"outer", c.outer},
                    {"points", std::move(points)},
                    {"kinds", std::move(kinds)},
                    {"adjacent", std::move(adjacent)}});
  }
  return nlohmann::ordered_json{{"curves", std::move(list)}}.dump() + "\n";
}

absl::Status WriteCurvesJson(const std::string& path, const std::vector<optimize::Curve>& curves) {
  return io::WriteFileAtomically(path, CurvesJson(curves));
}

}  // namespace primesh::exporter
