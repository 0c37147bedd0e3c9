// Shared by the scene benchmarks: running primesh (estimation + detection) on a benchmark scene,
// scoring a detection against the scene's truth and printing Markdown rows and diagnostics.
//
//   SceneRun ours = RunPrimesh(scene, /*threads=*/2, /*seed=*/1);
//   std::cout << MarkdownHeader() << MarkdownRow(scene, ours) << Diagnose(scene, ours);
#ifndef PRIMESH_BENCH_SCENE_RUNS_H_
#define PRIMESH_BENCH_SCENE_RUNS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "primesh/detect/shapes.h"
#include "tests/testing/benchmark_scenes.h"
#include "tests/testing/evaluation.h"

namespace primesh::bench {

// One method's run on one scene.
struct SceneRun {
  std::string method = {};                    // "primesh", "CGAL"
  std::string setting = {};                   // the parameters that matter (ε for CGAL)
  double normals_seconds = 0.0;               // per-point estimation / normal estimation
  double detect_seconds = 0.0;                // shape detection
  size_t min_support = 0;                     // ν, in points
  std::vector<int32_t> labels = {};           // per point: detected shape index, −1 = none
  std::vector<detect::ShapeType> types = {};  // per detected shape
  testing::DetectionScore score = {};
  std::string error = {};  // non-empty when the run failed
};

// Estimate + Detect with default options on `threads` threads; scored with ν as the smallest
// true shape asked for.
SceneRun RunPrimesh(const testing::BenchmarkScene& scene, int threads, uint64_t seed);

// Fills run.score from run.labels and run.types (true shapes below run.min_support ignored).
void Score(const testing::BenchmarkScene& scene, SceneRun& run);

std::string MarkdownHeader();
std::string MarkdownRow(const testing::BenchmarkScene& scene, const SceneRun& run);
// The missed true shapes (best IoU, the type that took them, how many pieces) and the unmatched
// detections (type, size, whose points they hold), one line each.
std::string Diagnose(const testing::BenchmarkScene& scene, const SceneRun& run);

}  // namespace primesh::bench

#endif  // PRIMESH_BENCH_SCENE_RUNS_H_
