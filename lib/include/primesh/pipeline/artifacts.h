// The files of a reconstruction, as `primesh reconstruct` writes them and the service serves
// them: labels.ply and primitives.json (the layout of `primesh detect`), curves.json and
// report.json.
//
//   PRIMESH_RETURN_IF_ERROR(WriteArtifacts("out", ReportInput{"scan.pcd", scan}, options,
//                                          context.threads(), cloud, reconstruction));
#ifndef PRIMESH_PIPELINE_ARTIFACTS_H_
#define PRIMESH_PIPELINE_ARTIFACTS_H_

#include <cstdint>
#include <string>
#include <string_view>

#include "absl/status/status.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/pipeline/reconstruct.h"

namespace primesh::pipeline {

inline constexpr std::string_view kLabelsFile = "labels.ply";
inline constexpr std::string_view kPrimitivesFile = "primitives.json";
inline constexpr std::string_view kCurvesFile = "curves.json";
inline constexpr std::string_view kReportFile = "report.json";

// What report.json says about the input.
struct ReportInput {
  std::string file;      // as given by the user
  std::string format;    // io::FormatName
  std::string encoding;  // io::ReadResult::encoding
  uint64_t points = 0;   // points read (valid ones)
  uint64_t dropped = 0;  // rows dropped for a non-finite coordinate
};

// report.json: input file and format, points read / dropped / outliers, counts of shapes and
// curves, `timings_s` per stage and `total`, threads, seed and every option used.
std::string ReportJson(const ReportInput& input, const ReconstructOptions& options, int threads,
                       const Reconstruction& reconstruction);

// Writes every file into the existing directory `dir`, each atomically (complete or absent).
absl::Status WriteArtifacts(const std::string& dir, const ReportInput& input,
                            const ReconstructOptions& options, int threads,
                            const cloud::PointCloud& cloud, const Reconstruction& reconstruction);

}  // namespace primesh::pipeline

#endif  // PRIMESH_PIPELINE_ARTIFACTS_H_
