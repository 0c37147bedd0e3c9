#include "primesh/estimate/estimate.h"

#include <chrono>
#include <cstdio>

#include "commands.h"
#include "exit_codes.h"
#include "input.h"
#include "job_args.h"
#include "primesh/export/estimates_ply.h"
#include "progress.h"

namespace primesh::cli {
namespace {

int RunEstimate(const JobArgs& args) {
  const auto start = std::chrono::steady_clock::now();
  std::optional<io::ReadResult> scan = ReadInput(args.input);
  if (!scan) return kExitBadInput;
  ProgressPrinter printer(args.quiet);
  RunContext context({.threads = args.threads, .progress = printer.Callback()});
  absl::StatusOr<estimate::PointEstimates> estimates =
      estimate::Estimate(scan->cloud, estimate::EstimateOptions{}, context);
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
                 "%zu by reciprocity, %zu off their surface; %zu took a converged neighbour's), "
                 "%.2f s on %d threads -> %s\n",
                 scan->cloud.size(), static_cast<unsigned long long>(scan->dropped),
                 estimates->outlier_count(), estimates->not_converged,
                 estimates->pruned_by_reciprocity, estimates->off_surface, estimates->adopted_count,
                 seconds, context.threads(), args.output.c_str());
  }
  return kExitDone;
}

}  // namespace

void RegisterEstimate(CLI::App& app, RunFunction& run) {
  auto args = std::make_shared<JobArgs>();
  CLI::App* sub = app.add_subcommand(
      "estimate", "Estimate per-point sampling radius, normal, noise and outlier flag (§2.1)");
  AddJobOptions(*sub, *args, "Output PLY (binary little endian)");
  sub->callback([&run, args] { run = [args] { return RunEstimate(*args); }; });
}

}  // namespace primesh::cli
