#include "primesh/pipeline/reconstruct.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <utility>

#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"
#include "primesh/detect/claim_outliers.h"

namespace primesh::pipeline {
namespace {

struct StageWeight {
  std::string_view stage;
  double weight;
};

// Shares of the run time, measured (2 threads): the bundled room scan (112k points) spends
// 0.75 s estimating, 11–23 s detecting, 0.4 s on boundaries, 0.1 s optimising and 0.005 s
// meshing; the generated 600k room 2.7 s / 1.9 s / –; a 60k-point box at 2 % noise 5 s / 13 s /
// 3 s / 0.02 s / 0.01 s. Detection dominates; the boundary step is a few per cent, the mesh
// (built from the curves alone) about one.
constexpr std::array<StageWeight, 5> kStageWeights = {
    {{"estimate", 0.25}, {"detect", 0.66}, {"boundary", 0.06}, {"optimize", 0.02}, {"mesh", 0.01}}};

absl::Status InStage(std::string_view stage, const absl::Status& status) {
  if (status.ok() || absl::IsCancelled(status) || absl::IsDeadlineExceeded(status)) return status;
  return absl::Status(status.code(), absl::StrCat(Absl(stage), ": ", status.message()));
}

class StageClock {
 public:
  explicit StageClock(std::vector<StageTiming>& timings) : timings_(timings) {}
  void Finish(std::string_view stage) {
    const auto now = std::chrono::steady_clock::now();
    timings_.push_back({std::string(stage), std::chrono::duration<double>(now - last_).count()});
    last_ = now;
  }

 private:
  std::vector<StageTiming>& timings_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace

absl::Status ReconstructOptions::Validate() const {
  if (absl::Status s = estimate.Validate(); !s.ok()) return InStage("estimate", s);
  if (absl::Status s = detect.Validate(); !s.ok()) return InStage("detect", s);
  if (absl::Status s = boundary.Validate(); !s.ok()) return InStage("boundary", s);
  if (absl::Status s = optimize.Validate(); !s.ok()) return InStage("optimize", s);
  if (absl::Status s = mesh.Validate(); !s.ok()) return InStage("mesh", s);
  return absl::OkStatus();
}

absl::StatusOr<Reconstruction> Reconstruct(const cloud::PointCloud& cloud,
                                           const ReconstructOptions& options, RunContext& context) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (cloud.empty()) return absl::InvalidArgumentError("the cloud has no points");
  const auto start = std::chrono::steady_clock::now();
  Reconstruction result;
  StageClock clock(result.timings);

  absl::StatusOr<estimate::PointEstimates> estimates =
      estimate::Estimate(cloud, options.estimate, context);
  if (!estimates.ok()) return InStage("estimate", estimates.status());
  result.estimates = *std::move(estimates);
  clock.Finish("estimate");

  detect::DetectOptions detect_options = options.detect;
  detect_options.seed = options.seed;
  absl::StatusOr<detect::Detection> detection =
      detect::Detect(cloud, result.estimates, detect_options, context);
  if (!detection.ok()) return InStage("detect", detection.status());
  result.detection = *std::move(detection);
  if (absl::StatusOr<size_t> claimed =
          detect::ClaimOutliers(cloud, detect_options, result.estimates, result.detection, context);
      !claimed.ok()) {
    return InStage("detect", claimed.status());
  }
  clock.Finish("detect");

  boundary::BoundaryOptions boundary_options = options.boundary;
  boundary_options.seed = options.seed;
  absl::StatusOr<boundary::BoundaryCurves> loops = boundary::FindBoundaries(
      cloud, result.estimates, result.detection, boundary_options, context);
  if (!loops.ok()) return InStage("boundary", loops.status());
  result.loops = *std::move(loops);
  clock.Finish("boundary");

  absl::StatusOr<optimize::OptimizedCurves> curves = optimize::OptimizeBoundaries(
      cloud, result.estimates, result.detection, result.loops, options.optimize, context);
  if (!curves.ok()) return InStage("optimize", curves.status());
  result.curves = *std::move(curves);
  clock.Finish("optimize");

  absl::StatusOr<mesh::MeshResult> mesh =
      mesh::BuildMesh(result.detection, result.curves, options.mesh, cloud.viewpoint, context);
  if (!mesh.ok()) return InStage("mesh", mesh.status());
  result.mesh = *std::move(mesh);
  clock.Finish("mesh");

  result.total_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

double OverallFraction(std::string_view stage, double fraction) {
  double done = 0.0;
  for (const StageWeight& w : kStageWeights) {
    if (w.stage == stage) return done + w.weight * std::clamp(fraction, 0.0, 1.0);
    done += w.weight;
  }
  return 0.0;
}

}  // namespace primesh::pipeline
