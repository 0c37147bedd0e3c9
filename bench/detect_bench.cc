// §2.1 estimation plus §2.2 detection on generated and real scans. Not run by ctest:
//   build/bin/detect_bench [--benchmark_filter=...]
#include <string>

#include "benchmark/benchmark.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/io/read.h"
#include "tests/testing/generators.h"

namespace primesh {
namespace {

void RunDetect(benchmark::State& state, const cloud::PointCloud& cloud) {
  detect::Detection result;
  for (auto _ : state) {
    RunContext context({.threads = static_cast<int>(state.range(0))});
    absl::StatusOr<estimate::PointEstimates> e =
        estimate::Estimate(cloud, estimate::EstimateOptions{}, context);
    if (!e.ok()) {
      state.SkipWithError(std::string(e.status().message()).c_str());
      return;
    }
    absl::StatusOr<detect::Detection> d = detect::Detect(cloud, *e, {}, context);
    if (!d.ok()) {
      state.SkipWithError(std::string(d.status().message()).c_str());
      return;
    }
    result = *std::move(d);
  }
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["primitives"] = static_cast<double>(result.primitives.size());
  state.counters["minimal_sets"] = static_cast<double>(result.candidates_drawn);
}

void BM_EstimateDetectGeneratedRoom600k(benchmark::State& state) {
  static const testing::LabeledCloud room = testing::RoomScene(594000, 0.005, 0.01, 1);
  RunDetect(state, room.cloud);
}

void BM_EstimateDetectRoomScan(benchmark::State& state) {
  absl::StatusOr<io::ReadResult> scan =
      io::ReadPointCloud(std::string(PRIMESH_SOURCE_DIR) + "/tests/data/room_scan1.pcd");
  if (!scan.ok()) {
    state.SkipWithError(std::string(scan.status().message()).c_str());
    return;
  }
  RunDetect(state, scan->cloud);
}

BENCHMARK(BM_EstimateDetectGeneratedRoom600k)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1);
BENCHMARK(BM_EstimateDetectRoomScan)->Arg(2)->Unit(benchmark::kSecond)->Iterations(1);

}  // namespace
}  // namespace primesh

BENCHMARK_MAIN();
