// The files of a reconstruction, as `primesh reconstruct` writes them and the service serves
// them: labels.ply and primitives.json (the layout of `primesh detect`), curves.json, the mesh in
// the requested formats (mesh.ply, mesh.drc, mesh.glb, mesh.obj; see primesh/export/mesh_*.h)
// and report.json.
//
//   PRIMESH_ASSIGN_OR_RETURN(MeshOutputs outputs, ParseMeshFormats("ply,glb"));
//   PRIMESH_RETURN_IF_ERROR(WriteArtifacts("out", ReportInput{"scan.pcd", scan}, options,
//                                          context.threads(), cloud, reconstruction, outputs));
#ifndef PRIMESH_PIPELINE_ARTIFACTS_H_
#define PRIMESH_PIPELINE_ARTIFACTS_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/export/mesh_drc.h"
#include "primesh/pipeline/reconstruct.h"

namespace primesh::pipeline {

inline constexpr std::string_view kLabelsFile = "labels.ply";
inline constexpr std::string_view kPrimitivesFile = "primitives.json";
inline constexpr std::string_view kCurvesFile = "curves.json";
inline constexpr std::string_view kReportFile = "report.json";
inline constexpr std::string_view kMeshPlyFile = "mesh.ply";
inline constexpr std::string_view kMeshDrcFile = "mesh.drc";
inline constexpr std::string_view kMeshGlbFile = "mesh.glb";
inline constexpr std::string_view kMeshObjFile = "mesh.obj";

// Which mesh files to write, and how Draco (mesh.drc, mesh.glb) quantises.
struct MeshOutputs {
  bool ply = true, drc = true, glb = true, obj = false;
  exporter::DracoOptions draco;
};

// A comma list of "ply", "drc", "glb", "obj" (repeats allowed, at least one), as `--format` takes
// it. kInvalidArgument naming the first unknown or empty value.
absl::StatusOr<MeshOutputs> ParseMeshFormats(std::string_view list);

// What report.json says about the input.
struct ReportInput {
  std::string file;      // as given by the user
  std::string format;    // io::FormatName
  std::string encoding;  // io::ReadResult::encoding
  uint64_t points = 0;   // points read (valid ones)
  uint64_t dropped = 0;  // rows dropped for a non-finite coordinate
};

// report.json: input file and format, points read / dropped / outliers, counts of shapes and
// curves, `timings_s` per stage and `total`, threads, seed, `mesh` (vertex and triangle counts,
// regions meshed / skipped / coarsened, warnings, tolerances, every check's result and the mesh
// files written) and every option used.
std::string ReportJson(const ReportInput& input, const ReconstructOptions& options, int threads,
                       const Reconstruction& reconstruction, const MeshOutputs& outputs = {});

// Writes every file into the existing directory `dir`, each atomically (complete or absent); the
// mesh files only as `outputs` asks, and none when the mesh has no triangles (report.json then
// lists no mesh files). kInvalidArgument for Draco options out of range; I/O errors as
// io::WriteFileAtomically.
absl::Status WriteArtifacts(const std::string& dir, const ReportInput& input,
                            const ReconstructOptions& options, int threads,
                            const cloud::PointCloud& cloud, const Reconstruction& reconstruction,
                            const MeshOutputs& outputs = {});

}  // namespace primesh::pipeline

#endif  // PRIMESH_PIPELINE_ARTIFACTS_H_
