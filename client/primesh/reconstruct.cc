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

int RunReconstruct(const JobArgs& args, const std::string& formats) {
  const absl::StatusOr<pipeline::MeshOutputs> outputs = pipeline::ParseMeshFormats(formats);
  if (!outputs.ok()) {
    std::fprintf(stderr, "primesh reconstruct: --format: %s\n",
                 std::string(outputs.status().message()).c_str());
    return kExitUsage;
  }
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
                                                scan->cloud, *result, *outputs);
      !s.ok()) {
    return ReportFailure(args.output, s);
  }
  if (!args.quiet) {
    std::fprintf(stderr,
                 "primesh reconstruct: %zu points, %zu outliers, %zu primitives, %zu curves, "
                 "%zu triangles, %.2f s on %d threads -> %s\n",
                 scan->cloud.size(), result->estimates.outlier_count(),
                 result->detection.primitives.size(), result->curves.curves.size(),
                 result->mesh.mesh.faces.size(), result->total_seconds, context.threads(),
                 args.output.c_str());
    const mesh::MeshChecks& c = result->mesh.checks;
    if (c.crack_edges > 0 || !c.edge_manifold || c.self_intersections > 0) {
      std::fprintf(stderr,
                   "primesh reconstruct: mesh has %zu crack edges, %zu non-manifold edges, %zu "
                   "self-intersections (see report.json)\n",
                   c.crack_edges, c.non_manifold_edges, c.self_intersections);
    }
  }
  return kExitDone;
}

}  // namespace

void RegisterReconstruct(CLI::App& app, RunFunction& run) {
  auto args = std::make_shared<JobArgs>();
  auto formats = std::make_shared<std::string>("ply,drc,glb");
  CLI::App* sub = app.add_subcommand(
      "reconstruct", "The whole method: shapes, boundary curves and the mesh (§2.1–2.5)");
  AddJobOptions(*sub, *args,
                "Output directory (labels.ply, primitives.json, curves.json, mesh.*, "
                "report.json)");
  sub->add_option("--format", *formats,
                  "Mesh files to write, a comma list of ply, drc, glb, obj (default ply,drc,glb)")
      ->check(
          [](const std::string& value) {
            const absl::StatusOr<pipeline::MeshOutputs> parsed = pipeline::ParseMeshFormats(value);
            return parsed.ok() ? std::string() : std::string(parsed.status().message());
          },
          "FORMATS");
  sub->callback(
      [&run, args, formats] { run = [args, formats] { return RunReconstruct(*args, *formats); }; });
}

}  // namespace primesh::cli
