// The whole method, one call: estimation (§2.1), detection (§2.2), boundary curves (§2.3), their
// optimisation (§2.4) and the stitched mesh (§2.5, oriented towards the cloud's viewpoint when it
// has one). The CLI and the server call only this module.
//
//   primesh::pipeline::ReconstructOptions options;
//   options.seed = 7;
//   primesh::RunContext context({.threads = 2, .progress = [](std::string_view stage, double f) {
//     Show(stage, primesh::pipeline::OverallFraction(stage, f));
//   }});
//   PRIMESH_ASSIGN_OR_RETURN(primesh::pipeline::Reconstruction r,
//                            primesh::pipeline::Reconstruct(cloud, options, context));
#ifndef PRIMESH_PIPELINE_RECONSTRUCT_H_
#define PRIMESH_PIPELINE_RECONSTRUCT_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "primesh/boundary/boundary.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/core/run_context.h"
#include "primesh/detect/efficient_ransac.h"
#include "primesh/estimate/estimate.h"
#include "primesh/mesh/mesh.h"
#include "primesh/optimize/optimize.h"

namespace primesh::pipeline {

// One options struct per stage, each with the paper's defaults; `seed` overrides the stages' own
// seeds so that one number reproduces the whole run.
struct ReconstructOptions {
  uint64_t seed = 1;
  estimate::EstimateOptions estimate;
  detect::DetectOptions detect;
  boundary::BoundaryOptions boundary;
  optimize::OptimizeOptions optimize;
  mesh::MeshOptions mesh;

  // The first invalid stage option, its message prefixed with the stage ("detect: …").
  absl::Status Validate() const;
};

struct StageTiming {
  std::string stage;  // the name the stage reports progress under
  double seconds = 0.0;
};

struct Reconstruction {
  estimate::PointEstimates estimates;
  detect::Detection detection;
  boundary::BoundaryCurves loops;    // §2.3's raw loops
  optimize::OptimizedCurves curves;  // §2.4's curves, one per loop
  mesh::MeshResult mesh;             // §2.5's mesh and its checks
  std::vector<StageTiming> timings;  // in run order
  double total_seconds = 0.0;
};

// kInvalidArgument for bad options or an empty cloud; kCancelled / kDeadlineExceeded from the
// context; any stage's error, its message prefixed with the stage.
absl::StatusOr<Reconstruction> Reconstruct(const cloud::PointCloud& cloud,
                                           const ReconstructOptions& options, RunContext& context);

// The fraction of the whole run that is done when `stage` reports `fraction` of itself, in
// [0, 1]: stages weigh what they took on the bundled room scan and the generated rooms, so that a
// progress bar moves evenly. An unknown stage maps to 0.
double OverallFraction(std::string_view stage, double fraction);

}  // namespace primesh::pipeline

#endif  // PRIMESH_PIPELINE_RECONSTRUCT_H_
