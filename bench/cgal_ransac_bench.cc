// Side by side on the simulated scenes, in one run on one machine: primesh (estimation +
// detection, defaults) and CGAL's Efficient RANSAC (Schnabel et al. 2007) with CGAL's PCA normals
// (oriented by a minimum spanning tree), planes, spheres, cylinders, cones and tori, probability
// 0.01, min_points = primesh's ν and the best global ε of a sweep. Built only when CGAL is found;
// primesh itself never depends on CGAL. Not run by ctest:
//   build/bin/cgal_ransac_bench [--threads=N] [--seed=N] [--quick] [--only=SCENE --points=N]
//                               [--repeat=N]
// --only/--points run one scene (room, facade, cad_part, pipe_rack) at one size; --repeat re-runs
// primesh and CGAL's normals plus its best setting N times and reports the median times.
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Shape_detection/Efficient_RANSAC.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/pca_estimate_normals.h>
#include <CGAL/property_map.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "absl/strings/str_format.h"
#include "bench/cgal_ransac.h"
#include "bench/scene_runs.h"
#include "oneapi/tbb/global_control.h"
#include "tests/testing/benchmark_scenes.h"

namespace primesh::bench {
namespace {

constexpr int kNeighbors = 12;  // CGAL's examples

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct CgalNormals {
  PwnVector points;
  double pca_seconds = 0.0;
  double orient_seconds = 0.0;
};

CgalNormals EstimateNormals(const cloud::PointCloud& cloud) {
  CgalNormals out;
  out.points.reserve(cloud.size());
  for (size_t k = 0; k < cloud.size(); ++k) {
    const Eigen::Vector3f& p = cloud.positions[k];
    out.points.emplace_back(Kernel::Point_3(p.x(), p.y(), p.z()), Kernel::Vector_3(0, 0, 0), k);
  }
  const auto params = CGAL::parameters::point_map(PointMap()).normal_map(NormalMap());
  auto start = std::chrono::steady_clock::now();
  CGAL::pca_estimate_normals<CGAL::Parallel_if_available_tag>(out.points, kNeighbors, params);
  out.pca_seconds = SecondsSince(start);
  start = std::chrono::steady_clock::now();
  CGAL::mst_orient_normals(out.points, kNeighbors, params);
  out.orient_seconds = SecondsSince(start);
  return out;
}

// One Efficient RANSAC run with global ε and cluster ε given as fractions of the bounding-box
// diagonal.
SceneRun RunRansac(const testing::BenchmarkScene& scene, PwnVector& points, size_t min_points,
                   double epsilon_fraction, double cluster_fraction) {
  const double diagonal = scene.points.cloud.BoundingBox().diagonal().norm();
  SceneRun run{.method = "CGAL",
               .setting = absl::StrFormat("ε %.4g, cluster ε %.4g × diag", epsilon_fraction,
                                          cluster_fraction),
               .min_support = min_points};
  const auto start = std::chrono::steady_clock::now();
  EfficientRansac ransac;
  DetectAllTypes(ransac, points, min_points, epsilon_fraction * diagonal,
                 cluster_fraction * diagonal);
  run.labels.assign(points.size(), -1);
  for (const auto& shape : ransac.shapes()) {
    const auto id = static_cast<int32_t>(run.types.size());
    run.types.push_back(CgalShapeType<Traits>(shape.get()));
    for (size_t i : shape->indices_of_assigned_points()) run.labels[std::get<2>(points[i])] = id;
  }
  run.detect_seconds = SecondsSince(start);
  Score(scene, run);
  return run;
}

struct Case {
  std::string name;
  size_t points;
  std::function<testing::BenchmarkScene(size_t, uint64_t)> make;
};

std::vector<Case> Cases(bool quick, const std::string& only, size_t points) {
  using primesh::testing::CadPartScene;
  using primesh::testing::IndoorRoomScene;
  using primesh::testing::PipeRackScene;
  using primesh::testing::StreetFacadeScene;
  auto cad = [](size_t n, uint64_t s) { return CadPartScene(n, 0.02, s); };
  const size_t n = quick ? 50'000 : 200'000;
  std::vector<Case> cases = {{"room", n, IndoorRoomScene},
                             {"facade", n, StreetFacadeScene},
                             {"cad_part", n, cad},
                             {"pipe_rack", n, PipeRackScene}};
  if (!only.empty()) {
    std::erase_if(cases, [&](const Case& c) { return c.name != only; });
    for (Case& c : cases) c.points = points;
    return cases;
  }
  if (!quick) cases.push_back({"room", 600'000, IndoorRoomScene});
  return cases;
}

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

bool Better(const SceneRun& a, const SceneRun& b) {
  const double fa = a.score.recall + a.score.precision, fb = b.score.recall + b.score.precision;
  return fa != fb ? fa > fb : a.detect_seconds < b.detect_seconds;
}

// The command line; main() only calls it, so that the body needs no namespace prefixes.
int Main(int argc, char** argv) {
  int threads = 2;
  uint64_t seed = 1;
  bool quick = false;
  std::string only;
  size_t points = 200'000;
  int repeat = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.starts_with("--only=")) {
      only = std::string(arg.substr(7));
    } else if (arg.starts_with("--points=")) {
      points = std::strtoull(argv[i] + 9, nullptr, 10);
    } else if (arg.starts_with("--repeat=")) {
      repeat = std::max(1, std::atoi(argv[i] + 9));
    } else if (arg.starts_with("--threads=")) {
      threads = std::atoi(argv[i] + 10);
    } else if (arg.starts_with("--seed=")) {
      seed = std::strtoull(argv[i] + 7, nullptr, 10);
    } else if (arg == "--quick") {
      quick = true;
    } else {
      std::cerr << "usage: cgal_ransac_bench [--threads=N] [--seed=N] [--quick] "
                   "[--only=SCENE --points=N] [--repeat=N]\n";
      return 2;
    }
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  // Global ε from about 3σ of the TLS room (0.0005 × diag) to 3σ of the 2 % CAD part (0.06);
  // cluster ε 0.005 × diag was never the best in trials and took up to 60 s a run, so it is left
  // out.
  const double epsilons[] = {0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.04, 0.06};
  const double cluster_epsilons[] = {0.01, 0.02};
  std::string table = MarkdownHeader(), sweeps, details;
  for (const Case& c : Cases(quick, only, points)) {
    const primesh::testing::BenchmarkScene scene = c.make(c.points, seed);
    SceneRun ours = RunPrimesh(scene, threads, seed);
    CgalNormals normals = EstimateNormals(scene.points.cloud);
    SceneRun best;
    double best_eps = 0, best_cluster = 0;
    sweeps += absl::StrFormat(
        "\n%s %d (CGAL normals: PCA %.1f s, MST orientation %.1f s)\n\n"
        "| ε × diag | cluster ε × diag | detected | recall | precision | "
        "RANSAC s |\n|---|---|---|---|---|---|\n",
        scene.name, scene.points.size(), normals.pca_seconds, normals.orient_seconds);
    for (double eps : epsilons) {
      for (double cluster : cluster_epsilons) {
        SceneRun run = RunRansac(scene, normals.points, ours.min_support, eps, cluster);
        sweeps += absl::StrFormat("| %g | %g | %d | %.2f | %.2f | %.1f |\n", eps, cluster,
                                  run.score.detected_shapes, run.score.recall, run.score.precision,
                                  run.detect_seconds);
        std::cerr << scene.name << " " << run.setting << " " << run.detect_seconds << " s\n";
        if (best.method.empty() || Better(run, best)) {
          best = std::move(run);
          best_eps = eps;
          best_cluster = cluster;
        }
      }
    }
    best.normals_seconds = normals.pca_seconds + normals.orient_seconds;
    if (repeat > 1) {
      std::vector<double> our_normals = {ours.normals_seconds}, our_detect = {ours.detect_seconds};
      std::vector<double> cgal_normals = {best.normals_seconds},
                          cgal_detect = {best.detect_seconds};
      for (int r = 1; r < repeat; ++r) {
        const SceneRun again = RunPrimesh(scene, threads, seed);
        our_normals.push_back(again.normals_seconds);
        our_detect.push_back(again.detect_seconds);
        CgalNormals n = EstimateNormals(scene.points.cloud);
        cgal_normals.push_back(n.pca_seconds + n.orient_seconds);
        cgal_detect.push_back(
            RunRansac(scene, n.points, ours.min_support, best_eps, best_cluster).detect_seconds);
      }
      ours.normals_seconds = Median(our_normals);
      ours.detect_seconds = Median(our_detect);
      best.normals_seconds = Median(cgal_normals);
      best.detect_seconds = Median(cgal_detect);
      sweeps += absl::StrFormat("\nmedian of %d runs: primesh %.2f + %.2f s, CGAL %.2f + %.2f s\n",
                                repeat, ours.normals_seconds, ours.detect_seconds,
                                best.normals_seconds, best.detect_seconds);
    }
    table += MarkdownRow(scene, ours) + MarkdownRow(scene, best);
    details += absl::StrFormat("\n%s %d, primesh:\n%s%s %d, CGAL (%s):\n%s", scene.name,
                               scene.points.size(), Diagnose(scene, ours), scene.name,
                               scene.points.size(), best.setting, Diagnose(scene, best));
    std::cout << MarkdownRow(scene, ours) << MarkdownRow(scene, best) << std::flush;
  }
  std::cout << "\n" << table << "\nCGAL sweeps:\n" << sweeps << details;
  return 0;
}

}  // namespace
}  // namespace primesh::bench

int main(int argc, char** argv) { return primesh::bench::Main(argc, argv); }
