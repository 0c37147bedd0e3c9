// Writes one simulated benchmark scene (tests/testing/benchmark_scenes.h) to files, so that
// primesh's CLI and the peers outside the library (scripts/bench) run on the same input:
//   DIR/cloud.ply      the scan: float x y z (what `primesh reconstruct` and the peers read)
//   DIR/labels.ply     per scan point its true label: int label (−1 = mixed pixel / outlier)
//   DIR/reference.ply  the noise-free dense reference of what the sensor could see:
//                      float x y z nx ny nz, int label
//   DIR/scene.json     name, points, diagonal, the noise σ (median true σ of the scan's inliers),
//                      the sensor, and the true shapes (primitives.json's layout, with label,
//                      name and point_count: the scan points carrying the label)
// Not run by ctest:
//   build/bin/export_scene --scene=room|facade|cad_part|pipe_rack -o DIR [--points=N]
//                          [--noise=F] [--density=D] [--seed=N]
// --noise is the CAD part's noise as a fraction of its diagonal (default 0.02); --density the
// reference's rays per scan ray in each direction (default 2: about 4× the points; 0 writes no
// reference).
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <string_view>
#include <vector>

#include "nlohmann/json.hpp"
#include "primesh/export/primitives_json.h"
#include "primesh/io/ply_writer.h"
#include "tests/testing/benchmark_scenes.h"

namespace primesh::bench {
namespace {

using nlohmann::json;

json Vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

// The true shapes in primitives.json's layout (type and parameters, as `primesh detect` writes
// them), each with its label, name and the number of scan points that carry it.
json ShapesJson(const testing::BenchmarkScene& scene) {
  std::vector<detect::Primitive> primitives;
  for (const testing::TrueShape& t : scene.shapes) primitives.push_back({.shape = t.shape});
  for (int label : scene.points.label) {
    if (label >= 0) ++primitives[label].point_count;
  }
  json shapes = json::parse(exporter::PrimitivesJson(primitives))["primitives"];
  for (size_t i = 0; i < shapes.size(); ++i) {
    shapes[i].erase("rms");
    shapes[i]["label"] = scene.shapes[i].label;
    shapes[i]["name"] = scene.shapes[i].name;
  }
  return shapes;
}

json SensorJson(const testing::Sensor& sensor) {
  struct Describe {
    json operator()(const testing::AreaSampling& s) const {
      return {{"kind", "area_sampling"}, {"points", s.points}};
    }
    json operator()(const testing::TerrestrialScanner& s) const {
      return {{"kind", "terrestrial"},
              {"position", Vec(s.position)},
              {"angular_step", s.azimuth_step},
              {"range_sigma", s.noise.sigma},
              {"range_sigma_per_range", s.noise.sigma_per_range},
              {"mixed_pixel_probability", s.mixed.probability}};
    }
    json operator()(const testing::MobileScanner& s) const {
      return {{"kind", "mobile"},
              {"line_spacing", s.line_spacing},
              {"profile_step", s.profile_step},
              {"range_sigma", s.noise.sigma},
              {"registration_translation_sigma", s.registration.translation_sigma},
              {"registration_rotation_sigma", s.registration.rotation_sigma},
              {"mixed_pixel_probability", s.mixed.probability}};
    }
  };
  return std::visit(Describe{}, sensor);
}

std::vector<float> Column(const std::vector<Eigen::Vector3f>& v, int axis) {
  std::vector<float> out(v.size());
  for (size_t k = 0; k < v.size(); ++k) out[k] = v[k][axis];
  return out;
}

absl::Status WriteXyz(const std::string& path, const testing::LabeledCloud& c, bool with_truth) {
  // PlyColumn refers to its values: keep them alive until the file is written.
  std::vector<std::vector<float>> values;
  const char* const names[] = {"x", "y", "z", "nx", "ny", "nz"};
  for (int axis = 0; axis < 3; ++axis) values.push_back(Column(c.cloud.positions, axis));
  if (with_truth) {
    for (int axis = 0; axis < 3; ++axis) values.push_back(Column(c.true_normals, axis));
  }
  std::vector<io::PlyColumn> columns;
  for (size_t i = 0; i < values.size(); ++i) columns.push_back({names[i], values[i]});
  const std::vector<int32_t> labels(c.label.begin(), c.label.end());
  if (with_truth) columns.push_back({"label", labels});
  return io::WritePlyVertices(path, columns);
}

testing::BenchmarkScene Make(const std::string& name, size_t points, double noise, uint64_t seed) {
  if (name == "room") return testing::IndoorRoomScene(points, seed);
  if (name == "facade") return testing::StreetFacadeScene(points, seed);
  if (name == "pipe_rack") return testing::PipeRackScene(points, seed);
  return testing::CadPartScene(points, noise, seed);
}

double MedianInlierSigma(const testing::LabeledCloud& c) {
  std::vector<float> sigma;
  for (size_t k = 0; k < c.size(); ++k) {
    if (c.label[k] >= 0) sigma.push_back(c.true_sigma[k]);
  }
  if (sigma.empty()) return 0.0;
  std::nth_element(sigma.begin(), sigma.begin() + sigma.size() / 2, sigma.end());
  return sigma[sigma.size() / 2];
}

// The command line; main() only calls it, so that the body needs no namespace prefixes.
int Main(int argc, char** argv) {
  std::string scene_name, dir;
  size_t points = 200'000;
  double noise = 0.02, density = 2.0;
  uint64_t seed = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.starts_with("--scene=")) {
      scene_name = std::string(arg.substr(8));
    } else if (arg.starts_with("--points=")) {
      points = std::strtoull(argv[i] + 9, nullptr, 10);
    } else if (arg.starts_with("--noise=")) {
      noise = std::atof(argv[i] + 8);
    } else if (arg.starts_with("--density=")) {
      density = std::atof(argv[i] + 10);
    } else if (arg.starts_with("--seed=")) {
      seed = std::strtoull(argv[i] + 7, nullptr, 10);
    } else if (arg == "-o" && i + 1 < argc) {
      dir = argv[++i];
    } else {
      dir.clear();
      break;
    }
  }
  static const std::vector<std::string> kScenes = {"room", "facade", "cad_part", "pipe_rack"};
  if (dir.empty() || std::find(kScenes.begin(), kScenes.end(), scene_name) == kScenes.end()) {
    std::cerr << "usage: export_scene --scene=room|facade|cad_part|pipe_rack -o DIR [--points=N] "
                 "[--noise=F] [--density=D] [--seed=N]\n";
    return 2;
  }
  const testing::BenchmarkScene scene = bench::Make(scene_name, points, noise, seed);
  const testing::LabeledCloud reference =
      density > 0 ? testing::NoiseFreeReference(scene, density, seed + 100)
                  : testing::LabeledCloud{};
  for (const auto& [file, status] :
       {std::pair{"cloud.ply", bench::WriteXyz(dir + "/cloud.ply", scene.points, false)},
        std::pair{"labels.ply", io::WritePlyVertices(
                                    dir + "/labels.ply",
                                    {{"label", std::vector<int32_t>(scene.points.label.begin(),
                                                                    scene.points.label.end())}})},
        std::pair{"reference.ply", density > 0
                                       ? bench::WriteXyz(dir + "/reference.ply", reference, true)
                                       : absl::OkStatus()}}) {
    if (!status.ok()) {
      std::cerr << "export_scene: " << file << ": " << status.message() << "\n";
      return 1;
    }
  }
  const nlohmann::json meta = {{"name", scene.name},
                               {"points", scene.points.size()},
                               {"reference_points", reference.size()},
                               {"reference_density", density},
                               {"seed", seed},
                               {"noise_fraction", scene_name == "cad_part" ? noise : 0.0},
                               {"diagonal", scene.points.cloud.BoundingBox().diagonal().norm()},
                               {"sigma", bench::MedianInlierSigma(scene.points)},
                               {"sensor", bench::SensorJson(scene.sensor)},
                               {"shapes", bench::ShapesJson(scene)}};
  std::ofstream(dir + "/scene.json") << meta.dump(1) << "\n";
  return 0;
}

}  // namespace
}  // namespace primesh::bench

int main(int argc, char** argv) { return primesh::bench::Main(argc, argv); }
