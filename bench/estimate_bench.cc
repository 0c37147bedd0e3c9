// Reading and §2.1 estimation on real and generated scans. Not run by ctest:
//   build/bin/estimate_bench [--benchmark_filter=...]
// Peak memory is reported as the counter peak_rss_mb (the process's high-water mark after the
// run) and bytes_per_point beyond the input, measured against the RSS before the cloud was made.
#include <sys/resource.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "benchmark/benchmark.h"
#include "primesh/estimate/estimate.h"
#include "primesh/io/read.h"
#include "tests/testing/generators.h"

namespace primesh {
namespace {

// The current resident set size, from /proc/self/statm.
double CurrentRssBytes() {
  std::ifstream statm("/proc/self/statm");
  int64_t pages = 0, resident = 0;
  statm >> pages >> resident;
  return static_cast<double>(resident) * 4096.0;
}

double PeakRssBytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

const std::string kRoomScan = std::string(PRIMESH_SOURCE_DIR) + "/tests/data/room_scan1.pcd";

void BM_ReadRoomScan(benchmark::State& state) {
  size_t points = 0;
  for (auto _ : state) {
    absl::StatusOr<io::ReadResult> scan = io::ReadPointCloud(kRoomScan);
    if (!scan.ok()) {
      state.SkipWithError(std::string(scan.status().message()).c_str());
      return;
    }
    points = scan->cloud.size();
  }
  state.counters["points"] = static_cast<double>(points);
}

void RunEstimate(benchmark::State& state, const cloud::PointCloud& cloud) {
  const double before = CurrentRssBytes();
  estimate::PointEstimates result;
  for (auto _ : state) {
    RunContext context({.threads = static_cast<int>(state.range(0))});
    absl::StatusOr<estimate::PointEstimates> e = estimate::Estimate(cloud, {}, context);
    if (!e.ok()) {
      state.SkipWithError(std::string(e.status().message()).c_str());
      return;
    }
    result = *std::move(e);
  }
  state.counters["points"] = static_cast<double>(cloud.size());
  state.counters["outliers"] = static_cast<double>(result.outlier_count());
  double level_sum = 0;
  for (size_t k = 0; k < result.level.size(); ++k) {
    if (!result.outlier[k]) level_sum += result.level[k];
  }
  state.counters["mean_level"] =
      level_sum / static_cast<double>(cloud.size() - result.outlier_count());
  state.counters["peak_rss_mb"] = PeakRssBytes() / 1e6;
  state.counters["bytes_per_point"] = (PeakRssBytes() - before) / static_cast<double>(cloud.size());
}

void BM_EstimateRoomScan(benchmark::State& state) {
  absl::StatusOr<io::ReadResult> scan = io::ReadPointCloud(kRoomScan);
  if (!scan.ok()) {
    state.SkipWithError(std::string(scan.status().message()).c_str());
    return;
  }
  RunEstimate(state, scan->cloud);
}

void BM_EstimateGeneratedRoom600k(benchmark::State& state) {
  static const testing::LabeledCloud room = testing::RoomScene(594000, 0.005, 0.01, 1);
  RunEstimate(state, room.cloud);
}

BENCHMARK(BM_ReadRoomScan)->Unit(benchmark::kMillisecond);
// Generated first: its peak-memory counter then measures it alone.
BENCHMARK(BM_EstimateGeneratedRoom600k)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2);
BENCHMARK(BM_EstimateRoomScan)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace primesh

BENCHMARK_MAIN();
