// Micro-benchmarks of the hot loops that estimate_bench and detect_bench (whole stages) do not
// isolate, so that a regression in one shows. Not run by ctest:
//   build/bin/hot_loops_bench [--benchmark_filter=...]
// * BM_BatchKnn: KdTree::BatchKnn over a 200k-point room scan (every point queried), k 8 / 16 /
//   32, 2 threads: the neighbourhoods of §2.1.
// * BM_ScoreCandidate: the per-point work of scoring one candidate shape against 200k points
//   (§2.2: distance within the point's tolerance, normal deviation, then the parameter-domain
//   bitmap's largest component) with the library's Distance, NormalAt, Parameterize and
//   LargestComponent, for a plane, a cylinder and a torus.
// * BM_TriangulateRegion: the mesh module's constrained Delaunay triangulation with refinement
//   (CGAL) of one region — a 10 × 10 square with 24 round holes — at three edge lengths.
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "benchmark/benchmark.h"
#include "lib/src/detect/bitmap.h"
#include "lib/src/mesh/triangulate.h"
#include "primesh/cloud/kd_tree.h"
#include "primesh/detect/shapes.h"
#include "tests/testing/benchmark_scenes.h"
#include "tests/testing/generators.h"

namespace primesh {
namespace {

const testing::BenchmarkScene& Room200k() {
  static const testing::BenchmarkScene room = testing::IndoorRoomScene(200'000, 1);
  return room;
}

void BM_BatchKnn(benchmark::State& state) {
  const std::vector<Eigen::Vector3f>& points = Room200k().points.cloud.positions;
  const cloud::KdTree tree(points);
  RunContext context({.threads = 2});
  for (auto _ : state) {
    absl::StatusOr<cloud::KnnTable> table =
        tree.BatchKnn(points, static_cast<size_t>(state.range(0)), context);
    if (!table.ok()) {
      state.SkipWithError(std::string(table.status().message()).c_str());
      return;
    }
    benchmark::DoNotOptimize(table->indices.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(points.size()));
}
BENCHMARK(BM_BatchKnn)->Arg(8)->Arg(16)->Arg(32)->Unit(benchmark::kMillisecond);

// 200k noisy points on the shape's own surface with their true normals, and the shape.
struct ScoringInput {
  detect::Shape shape;
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
};

ScoringInput MakeScoringInput(int which) {
  testing::LabeledCloud c;
  ScoringInput in{detect::Plane{Eigen::Vector3d::UnitZ(), 0.0}, {}, {}};
  const size_t n = 200'000;
  if (which == 0) {
    c = testing::SampleRectangle({0, 0, 0}, {10, 0, 0}, {0, 10, 0}, n, 1);
  } else if (which == 1) {
    c = testing::SampleCylinder({0, 0, 0}, Eigen::Vector3d::UnitZ(), 1.0, 10.0, n, 1);
    in.shape = detect::Cylinder{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 1.0};
  } else {
    c = testing::SampleTorus({0, 0, 0}, Eigen::Vector3d::UnitZ(), 3.0, 1.0, n, 1);
    in.shape = detect::Torus{Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitZ(), 3.0, 1.0};
  }
  testing::AddNormalNoise(c, 0.01, 2);
  for (size_t k = 0; k < c.size(); ++k) {
    in.points.push_back(c.cloud.positions[k].cast<double>());
    in.normals.push_back(c.true_normals[k].cast<double>());
  }
  return in;
}

void BM_ScoreCandidate(benchmark::State& state) {
  static const ScoringInput inputs[] = {MakeScoringInput(0), MakeScoringInput(1),
                                        MakeScoringInput(2)};
  const ScoringInput& in = inputs[state.range(0)];
  const double tolerance = 0.03, cos_angle = std::cos(25.0 * std::numbers::pi / 180.0);
  const detect::internal::CellGrid grid(0.05, detect::DomainPeriods(in.shape));
  size_t support = 0;
  for (auto _ : state) {
    std::vector<Eigen::Vector2d> uv;
    for (size_t k = 0; k < in.points.size(); ++k) {
      const Eigen::Vector3d& p = in.points[k];
      if (detect::Distance(in.shape, p) > tolerance) continue;
      if (std::abs(detect::NormalAt(in.shape, p).dot(in.normals[k])) < cos_angle) continue;
      uv.push_back(detect::Parameterize(in.shape, p));
    }
    support = detect::internal::LargestComponent(uv, grid).size();
    benchmark::DoNotOptimize(support);
  }
  state.counters["support"] = static_cast<double>(support);
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(in.points.size()));
  state.SetLabel(state.range(0) == 0 ? "plane" : state.range(0) == 1 ? "cylinder" : "torus");
}
BENCHMARK(BM_ScoreCandidate)->DenseRange(0, 2)->Unit(benchmark::kMillisecond);

mesh::internal::Domain2 SquareWithHoles() {
  mesh::internal::Domain2 d;
  auto add_loop = [&](const std::vector<Eigen::Vector2d>& ring) {
    std::vector<int> loop;
    for (const Eigen::Vector2d& p : ring) {
      loop.push_back(static_cast<int>(d.points.size()));
      d.points.push_back(p);
    }
    d.loops.push_back(std::move(loop));
  };
  add_loop({{0, 0}, {10, 0}, {10, 10}, {0, 10}});
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 4; ++j) {
      std::vector<Eigen::Vector2d> ring;
      for (int s = 0; s < 48; ++s) {
        const double a = -2.0 * std::numbers::pi * s / 48;  // clockwise, as a hole
        ring.emplace_back(1.0 + 1.6 * i + 0.4 * std::cos(a), 1.5 + 2.3 * j + 0.4 * std::sin(a));
      }
      add_loop(ring);
    }
  }
  return d;
}

void BM_TriangulateRegion(benchmark::State& state) {
  static const mesh::internal::Domain2 domain = SquareWithHoles();
  const double max_edge = 1.0 / static_cast<double>(state.range(0));
  size_t triangles = 0;
  for (auto _ : state) {
    absl::StatusOr<mesh::internal::Triangulation2> t =
        mesh::internal::Triangulate(domain, max_edge, 20.0, 10'000'000);
    if (!t.ok()) {
      state.SkipWithError(std::string(t.status().message()).c_str());
      return;
    }
    triangles = t->triangles.size();
  }
  state.counters["triangles"] = static_cast<double>(triangles);
  state.counters["max_edge"] = max_edge;
}
BENCHMARK(BM_TriangulateRegion)->Arg(2)->Arg(5)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace primesh

BENCHMARK_MAIN();
