// CGAL's shape detection on a point-cloud file, for scripts/bench (a peer outside the library):
// PCA normals (12 neighbours, unoriented: neither method needs orientation), then for each global
// ε of a sweep Efficient RANSAC (Schnabel et al. 2007: planes, spheres, cylinders, cones, tori;
// probability 0.01, cluster ε 0.01 × diagonal, normal threshold 0.9) and region growing of planes
// (CGAL 5.5 Shape_detection on a point set: 12 neighbours, distance ε, 25°, least-squares
// seeding). Writes per run DIR/<method>_<i>.i32 (per input point its shape index, −1 = none,
// raw little-endian int32) and DIR/cgal.json (timings, and per run the setting, time and the
// shapes' types). Not run by ctest:
//   build/bin/cgal_peers INPUT -o DIR --min-points=N [--epsilons=F,F,...] [--threads=N]
//                        [--methods=ransac,region_growing] [--orient]
// --epsilons are fractions of the bounding-box diagonal (default 0.0005,0.001,0.002,0.005,0.01,
// 0.02); --methods the methods to run (default both). CGAL 5.5's plane region growing takes about
// 130 s a run on 600k points and grows faster than linearly (it refits the plane of a growing
// region over all of its points), so scripts/bench leaves it out of the largest runs. --orient
// also orients the normals by CGAL's minimum spanning tree (12 neighbours) and times it (neither
// method needs it; issue 3's timing target counted it as part of CGAL's normals).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Shape_detection/Efficient_RANSAC.h>
#include <CGAL/Shape_detection/Region_growing/Region_growing.h>
#include <CGAL/Shape_detection/Region_growing/Region_growing_on_point_set.h>
#include <CGAL/mst_orient_normals.h>
#include <CGAL/pca_estimate_normals.h>
#include <CGAL/property_map.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "bench/cgal_ransac.h"
#include "nlohmann/json.hpp"
#include "oneapi/tbb/global_control.h"
#include "primesh/io/read.h"

namespace primesh::bench {
namespace {

namespace rg = CGAL::Shape_detection::Point_set;
using NeighborQuery = rg::K_neighbor_query<Kernel, PwnVector, PointMap>;
using PlaneRegion = rg::Least_squares_plane_fit_region<Kernel, PwnVector, PointMap, NormalMap>;
using PlaneSorting =
    rg::Least_squares_plane_fit_sorting<Kernel, PwnVector, NeighborQuery, PointMap>;
using RegionGrowing = CGAL::Shape_detection::Region_growing<PwnVector, NeighborQuery, PlaneRegion,
                                                            typename PlaneSorting::Seed_map>;

constexpr int kNeighbors = 12;  // CGAL's examples

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

struct Run {
  std::string method = {};
  double epsilon_fraction = 0.0;
  double seconds = 0.0;
  std::vector<std::string> types = {};
  std::vector<int32_t> labels = {};
};

// Efficient RANSAC reorders its input range: it runs on a copy, mapped back by the stored index.
Run RunRansac(const PwnVector& input, size_t min_points, double diagonal, double epsilon_fraction) {
  Run run{.method = "cgal_ransac", .epsilon_fraction = epsilon_fraction};
  PwnVector points = input;
  const auto start = std::chrono::steady_clock::now();
  EfficientRansac ransac;
  DetectAllTypes(ransac, points, min_points, epsilon_fraction * diagonal, 0.01 * diagonal);
  run.labels.assign(points.size(), -1);
  for (const auto& shape : ransac.shapes()) {
    const auto id = static_cast<int32_t>(run.types.size());
    run.types.emplace_back(detect::ShapeTypeName(CgalShapeType<Traits>(shape.get())));
    for (size_t i : shape->indices_of_assigned_points()) run.labels[std::get<2>(points[i])] = id;
  }
  run.seconds = SecondsSince(start);
  return run;
}

Run RunRegionGrowing(const PwnVector& points, size_t min_points, double diagonal,
                     double epsilon_fraction) {
  Run run{.method = "cgal_region_growing", .epsilon_fraction = epsilon_fraction};
  const auto start = std::chrono::steady_clock::now();
  NeighborQuery neighbors(points, kNeighbors, PointMap());
  PlaneRegion region(points, epsilon_fraction * diagonal, /*angle_threshold=*/25.0, min_points,
                     PointMap(), NormalMap());
  PlaneSorting sorting(points, neighbors, PointMap());
  sorting.sort();
  RegionGrowing growing(points, neighbors, region, sorting.seed_map());
  std::vector<std::vector<size_t>> regions;
  growing.detect(std::back_inserter(regions));
  run.labels.assign(points.size(), -1);
  for (const std::vector<size_t>& r : regions) {
    const auto id = static_cast<int32_t>(run.types.size());
    run.types.push_back("plane");
    for (size_t i : r) run.labels[std::get<2>(points[i])] = id;
  }
  run.seconds = SecondsSince(start);
  return run;
}

bool WriteLabels(const std::string& path, const std::vector<int32_t>& labels) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(labels.data()),
            static_cast<std::streamsize>(labels.size() * sizeof(int32_t)));
  return static_cast<bool>(out);
}

// The command line; main() only calls it, so that the body needs no namespace prefixes.
int Main(int argc, char** argv) {
  std::string input, dir;
  size_t min_points = 0;
  int threads = 2;
  bool run_ransac = true, run_region_growing = true, orient = false;
  std::vector<double> epsilons = {0.0005, 0.001, 0.002, 0.005, 0.01, 0.02};
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-o" && i + 1 < argc) {
      dir = argv[++i];
    } else if (arg.starts_with("--min-points=")) {
      min_points = std::strtoull(argv[i] + 13, nullptr, 10);
    } else if (arg.starts_with("--methods=")) {
      const std::string methods(arg.substr(10));
      run_ransac = methods.find("ransac") != std::string::npos;
      run_region_growing = methods.find("region_growing") != std::string::npos;
    } else if (arg == "--orient") {
      orient = true;
    } else if (arg.starts_with("--threads=")) {
      threads = std::atoi(argv[i] + 10);
    } else if (arg.starts_with("--epsilons=")) {
      epsilons.clear();
      std::istringstream list{std::string(arg.substr(11))};
      for (std::string e; std::getline(list, e, ',');) epsilons.push_back(std::atof(e.c_str()));
    } else if (!arg.starts_with("-") && input.empty()) {
      input = std::string(arg);
    } else {
      input.clear();
      break;
    }
  }
  if (input.empty() || dir.empty() || min_points == 0 || epsilons.empty()) {
    std::cerr << "usage: cgal_peers INPUT -o DIR --min-points=N [--epsilons=F,F,...] "
                 "[--threads=N] [--methods=ransac,region_growing] [--orient]\n";
    return 2;
  }
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  absl::StatusOr<primesh::io::ReadResult> scan = primesh::io::ReadPointCloud(input);
  if (!scan.ok()) {
    std::cerr << "cgal_peers: " << scan.status().message() << "\n";
    return 3;
  }
  const primesh::cloud::PointCloud& cloud = scan->cloud;
  const double diagonal = cloud.BoundingBox().diagonal().norm();
  PwnVector points;
  points.reserve(cloud.size());
  for (size_t k = 0; k < cloud.size(); ++k) {
    const Eigen::Vector3f& p = cloud.positions[k];
    points.emplace_back(Kernel::Point_3(p.x(), p.y(), p.z()), Kernel::Vector_3(0, 0, 0), k);
  }
  const auto start = std::chrono::steady_clock::now();
  CGAL::pca_estimate_normals<CGAL::Parallel_if_available_tag>(
      points, kNeighbors, CGAL::parameters::point_map(PointMap()).normal_map(NormalMap()));
  const double normals_seconds = SecondsSince(start);
  double orient_seconds = 0.0;
  if (orient) {
    const auto orient_start = std::chrono::steady_clock::now();
    CGAL::mst_orient_normals(points, kNeighbors,
                             CGAL::parameters::point_map(PointMap()).normal_map(NormalMap()));
    orient_seconds = SecondsSince(orient_start);
  }
  // cgal.json is rewritten after every run, so that a run CGAL aborts in (it has thrown
  // std::length_error at an ε of a third of the diagonal) leaves the earlier ones.
  nlohmann::json out = {{"input", input},
                        {"points", cloud.size()},
                        {"diagonal", diagonal},
                        {"min_points", min_points},
                        {"threads", threads},
                        {"normals_seconds", normals_seconds},
                        {"orient_seconds", orient_seconds},
                        {"runs", nlohmann::json::array()}};
  int index = 0;
  for (const bool ransac : {true, false}) {
    if (!(ransac ? run_ransac : run_region_growing)) continue;
    for (double eps : epsilons) {
      const Run run = ransac ? RunRansac(points, min_points, diagonal, eps)
                             : RunRegionGrowing(points, min_points, diagonal, eps);
      const std::string file = run.method + "_" + std::to_string(index++) + ".i32";
      if (!WriteLabels(std::string(dir).append("/").append(file), run.labels)) {
        std::cerr << "cgal_peers: cannot write " << dir << "/" << file << "\n";
        return 1;
      }
      out["runs"].push_back({{"method", run.method},
                             {"epsilon_fraction", eps},
                             {"seconds", run.seconds},
                             {"types", run.types},
                             {"labels", file}});
      std::ofstream(dir + "/cgal.json") << out.dump(1) << "\n";
      std::cerr << run.method << " ε " << eps << " × diag: " << run.types.size() << " shapes, "
                << run.seconds << " s\n";
    }
  }
  return 0;
}

}  // namespace
}  // namespace primesh::bench

int main(int argc, char** argv) { return primesh::bench::Main(argc, argv); }
