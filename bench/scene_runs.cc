#include "bench/scene_runs.h"

#include <chrono>
#include <map>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "primesh/core/absl_compat.h"
#include "primesh/detect/claim_outliers.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/estimate/estimate.h"

namespace primesh::bench {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::string TypeName(detect::ShapeType type) {
  static const char* const kNames[] = {"plane", "sphere", "cylinder", "cone", "torus"};
  return kNames[static_cast<int>(type)];
}

std::string TrueName(const testing::BenchmarkScene& scene, int label) {
  return label < 0 ? std::string("outliers") : scene.shapes[label].name;
}

}  // namespace

SceneRun RunPrimesh(const testing::BenchmarkScene& scene, int threads, uint64_t seed) {
  SceneRun run{.method = "primesh", .setting = "defaults (nσ_k, ν derived)"};
  RunContext context({.threads = threads});
  const cloud::PointCloud& cloud = scene.points.cloud;
  auto start = std::chrono::steady_clock::now();
  absl::StatusOr<estimate::PointEstimates> e =
      estimate::Estimate(cloud, estimate::EstimateOptions{}, context);
  run.normals_seconds = SecondsSince(start);
  if (!e.ok()) {
    run.error = std::string(e.status().message());
    return run;
  }
  detect::DetectOptions options;
  options.seed = seed;
  start = std::chrono::steady_clock::now();
  absl::StatusOr<detect::Detection> d = detect::Detect(cloud, *e, options, context);
  if (d.ok()) {
    if (absl::StatusOr<size_t> claimed = detect::ClaimOutliers(cloud, options, *e, *d, context);
        !claimed.ok()) {
      d = claimed.status();
    }
  }
  run.detect_seconds = SecondsSince(start);
  if (!d.ok()) {
    run.error = std::string(d.status().message());
    return run;
  }
  run.min_support = d->min_support;
  run.labels = std::move(d->labels);
  for (const detect::Primitive& p : d->primitives) run.types.push_back(detect::TypeOf(p.shape));
  Score(scene, run);
  return run;
}

void Score(const testing::BenchmarkScene& scene, SceneRun& run) {
  run.score = testing::ScoreDetection(scene.points.label, scene.shapes, run.labels, run.types,
                                      {.min_true_points = run.min_support});
}

std::string MarkdownHeader() {
  return "| scene | points | method | setting | ν | true shapes (≥ ν / all seen) | detected | "
         "matched | recall | precision | normals s | detect s | total s |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string MarkdownRow(const testing::BenchmarkScene& scene, const SceneRun& run) {
  if (!run.error.empty()) {
    return absl::StrFormat("| %s | %d | %s | %s | failed: %s |\n", scene.name, scene.points.size(),
                           run.method, run.setting, run.error);
  }
  size_t seen = 0;
  for (const testing::TrueShapeReport& t : run.score.truth) seen += t.points > 0;
  return absl::StrFormat(
      "| %s | %d | %s | %s | %d | %d / %d | %d | %d | %.2f | %.2f | %.1f | %.1f | %.1f |\n",
      scene.name, scene.points.size(), run.method, run.setting, run.min_support,
      run.score.true_shapes, seen, run.score.detected_shapes, run.score.matched, run.score.recall,
      run.score.precision, run.normals_seconds, run.detect_seconds,
      run.normals_seconds + run.detect_seconds);
}

std::string Diagnose(const testing::BenchmarkScene& scene, const SceneRun& run) {
  std::string out;
  for (size_t t = 0; t < run.score.truth.size(); ++t) {
    const testing::TrueShapeReport& r = run.score.truth[t];
    if (!r.evaluated || r.matched >= 0) continue;
    absl::StrAppend(
        &out, absl::StrFormat("  missed %s (%s, %d points): best IoU %.2f", scene.shapes[t].name,
                              TypeName(testing::TypeOfShape(scene.shapes[t].shape)), r.points,
                              r.best_iou));
    if (r.best_detected >= 0) {
      absl::StrAppend(&out, " with a ", TypeName(run.types[r.best_detected]));
    }
    absl::StrAppend(&out, absl::StrFormat(", %d piece(s) of ≥ 10 %%\n", r.pieces));
  }
  for (size_t d = 0; d < run.score.detected.size(); ++d) {
    const testing::DetectedShapeReport& r = run.score.detected[d];
    if (r.matched_label >= 0) continue;
    absl::StrAppend(
        &out, absl::StrFormat("  extra %s #%d (%d points): %.0f %% of its points from %s\n",
                              TypeName(run.types[d]), d, r.points, 100.0 * r.dominant_fraction,
                              TrueName(scene, r.dominant_label)));
  }
  return out;
}

}  // namespace primesh::bench
