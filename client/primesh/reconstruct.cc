#include "primesh/pipeline/reconstruct.h"

#include <cstdio>
#include <filesystem>

#include "commands.h"
#include "exit_codes.h"
#include "input.h"
#include "job_args.h"
#include "primesh/pipeline/artifacts.h"
#include "progress.h"

namespace primesh::cli {
namespace {

int RunReconstruct(const JobArgs& args) {
  std::optional<io::ReadResult> scan = ReadInput(args.input);
  if (!scan) return kExitBadInput;
  if (!CreateOutputDirectory(args.output)) return kExitFailed;
  ProgressPrinter printer(args.quiet);
  RunContext context({.threads = args.threads, .progress = printer.Callback()});
  pipeline::ReconstructOptions options;
  options.seed = args.seed;
  absl::StatusOr<pipeline::Reconstruction> result =
      pipeline::Reconstruct(scan->cloud, options, context);
  printer.Finish();
  if (!result.ok()) return ReportFailure("reconstruct", result.status());
  const pipeline::ReportInput input{.file = args.input,
                                    .format = std::string(io::FormatName(scan->format)),
                                    .encoding = scan->encoding,
                                    .points = scan->cloud.size(),
                                    .dropped = scan->dropped};
  if (absl::Status s = pipeline::WriteArtifacts(args.output, input, options, context.threads(),
                                                scan->cloud, *result);
      !s.ok()) {
    return ReportFailure(args.output, s);
  }
  if (!args.quiet) {
    std::fprintf(stderr,
                 "primesh reconstruct: %zu points, %zu outliers, %zu primitives, %zu curves, "
                 "%.2f s on %d threads -> %s\n",
                 scan->cloud.size(), result->estimates.outlier_count(),
                 result->detection.primitives.size(), result->curves.curves.size(),
                 result->total_seconds, context.threads(), args.output.c_str());
  }
  return kExitDone;
}

}  // namespace

void RegisterReconstruct(CLI::App& app, RunFunction& run) {
  auto args = std::make_shared<JobArgs>();
  CLI::App* sub = app.add_subcommand(
      "reconstruct", "The whole method: shapes, boundary curves and the mesh (§2.1–2.5)");
  AddJobOptions(*sub, *args,
                "Output directory (labels.ply, primitives.json, curves.json, report.json)");
  sub->callback([&run, args] { run = [args] { return RunReconstruct(*args); }; });
}

}  // namespace primesh::cli
