#include "primesh/estimate/estimate.h"

namespace primesh::estimate {

absl::StatusOr<PointEstimates> Estimate(const cloud::PointCloud&, const cloud::KdTree&,
                                        const EstimateOptions&, RunContext&) {
  return absl::UnimplementedError("Estimate: being written");
}

}  // namespace primesh::estimate
