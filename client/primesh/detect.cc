#include <chrono>
#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "exit_codes.h"
#include "input.h"
#include "job_args.h"
#include "primesh/detect/claim_outliers.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/estimate/estimate.h"
#include "primesh/export/estimates_ply.h"
#include "primesh/export/primitives_json.h"
#include "progress.h"

namespace primesh::cli {
namespace {

int RunDetect(const JobArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  std::optional<io::ReadResult> scan = ReadInput(args.input);
  if (!scan) return kExitBadInput;
  if (!CreateOutputDirectory(args.output)) return kExitFailed;
  ProgressPrinter printer(args.quiet);
  RunContext context({.threads = args.threads, .progress = printer.Callback()});
  absl::StatusOr<estimate::PointEstimates> estimates =
      estimate::Estimate(scan->cloud, estimate::EstimateOptions{}, context);
  if (!estimates.ok()) return ReportFailure("estimate", estimates.status());
  detect::DetectOptions options;
  options.seed = args.seed;
  absl::StatusOr<detect::Detection> detection =
      detect::Detect(scan->cloud, *estimates, options, context);
  if (!detection.ok()) {
    printer.Finish();
    return ReportFailure("detect", detection.status());
  }
  const absl::StatusOr<size_t> claimed =
      detect::ClaimOutliers(scan->cloud, options, *estimates, *detection, context);
  printer.Finish();
  if (!claimed.ok()) return ReportFailure("detect", claimed.status());
  const std::string labels = (std::filesystem::path(args.output) / "labels.ply").string();
  const std::string primitives = (std::filesystem::path(args.output) / "primitives.json").string();
  if (absl::Status s =
          exporter::WriteEstimatesPly(labels, scan->cloud, *estimates,
                                      {{"primitive", std::span<const int32_t>(detection->labels)}});
      !s.ok()) {
    return ReportFailure(labels, s);
  }
  if (absl::Status s = exporter::WritePrimitivesJson(primitives, detection->primitives); !s.ok()) {
    return ReportFailure(primitives, s);
  }
  if (!args.quiet) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr,
                 "primesh detect: %zu points, %zu outliers (%zu of them claimed by shapes), %zu "
                 "primitives (ν = %zu, %zu minimal sets drawn), %.2f s on %d threads -> %s\n",
                 scan->cloud.size(), estimates->outlier_count(), *claimed,
                 detection->primitives.size(), detection->min_support, detection->candidates_drawn,
                 seconds, context.threads(), args.output.c_str());
  }
  return kExitDone;
}

}  // namespace

void RegisterDetect(CLI::App& app, RunFunction& run) {
  auto args = std::make_shared<JobArgs>();
  CLI::App* sub = app.add_subcommand(
      "detect", "Detect planes, spheres, cylinders, cones and tori (§2.2, Efficient RANSAC)");
  AddJobOptions(*sub, *args, "Output directory (labels.ply, primitives.json)");
  sub->callback([&run, args] { run = [args] { return RunDetect(*args); }; });
}

}  // namespace primesh::cli
