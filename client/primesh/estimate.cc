#include "primesh/estimate/estimate.h"

#include <chrono>
#include <cstdio>

#include "commands.h"
#include "exit_codes.h"
#include "input.h"
#include "primesh/export/estimates_ply.h"
#include "progress.h"

namespace primesh::cli {
namespace {

struct EstimateArgs {
  std::string input;
  std::string output;
  int threads = 0;
  uint64_t seed = 1;
  bool quiet = false;
};

int RunEstimate(const EstimateArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  std::optional<io::ReadResult> scan = ReadInput(args.input);
  if (!scan) return kExitBadInput;
  ProgressPrinter printer(args.quiet);
  RunContext context({.threads = args.threads, .progress = printer.Callback()});
  const estimate::EstimateOptions options;
  absl::StatusOr<estimate::PointEstimates> estimates =
      estimate::Estimate(scan->cloud, options, context);
  printer.Finish();
  if (!estimates.ok()) return ReportFailure("estimate", estimates.status());
  if (absl::Status s = exporter::WriteEstimatesPly(args.output, scan->cloud, *estimates); !s.ok()) {
    return ReportFailure(args.output, s);
  }
  if (!args.quiet) {
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::fprintf(stderr,
                 "primesh estimate: %zu points (%llu dropped), %zu outliers (%zu not converged, "
                 "%zu by reciprocity), %.2f s on %d threads -> %s\n",
                 scan->cloud.size(), static_cast<unsigned long long>(scan->dropped),
                 estimates->outlier_count(), estimates->not_converged,
                 estimates->pruned_by_reciprocity, seconds, context.threads(), args.output.c_str());
  }
  return kExitDone;
}

}  // namespace

void RegisterEstimate(CLI::App& app, RunFunction& run) {
  auto args = std::make_shared<EstimateArgs>();
  CLI::App* sub = app.add_subcommand(
      "estimate", "Estimate per-point sampling radius, normal, noise and outlier flag (§2.1)");
  sub->add_option("INPUT", args->input, "Point cloud (PLY, PCD, LAS, XYZ, PTS, CSV)")->required();
  sub->add_option("-o,--output", args->output, "Output PLY (binary little endian)")->required();
  sub->add_option("--threads", args->threads, "Worker threads (0 = all cores)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", args->seed,
                  "Random seed (estimation draws no random numbers; kept for uniformity)");
  sub->add_flag("--quiet", args->quiet, "Print nothing on stderr");
  sub->callback([&run, args] { run = [args] { return RunEstimate(*args); }; });
}

}  // namespace primesh::cli
