// The per-point result file of `primesh estimate` (and, with a label column, of `detect`):
// binary little-endian PLY, one vertex per point in cloud order, with
// `float x y z nx ny nz radius sigma` and `uchar outlier`, then any extra columns.
//
//   PRIMESH_RETURN_IF_ERROR(WriteEstimatesPly("est.ply", cloud, estimates));
//   PRIMESH_RETURN_IF_ERROR(WriteEstimatesPly("labels.ply", cloud, estimates,
//                                             {{"primitive", std::span<const int32_t>(labels)}}));
#ifndef PRIMESH_EXPORT_ESTIMATES_PLY_H_
#define PRIMESH_EXPORT_ESTIMATES_PLY_H_

#include <string>
#include <vector>

#include "absl/status/status.h"
#include "primesh/cloud/point_cloud.h"
#include "primesh/estimate/estimate.h"
#include "primesh/io/ply_writer.h"

namespace primesh::exporter {

// kInvalidArgument when the estimates or extra columns do not have one entry per point.
absl::Status WriteEstimatesPly(const std::string& path, const cloud::PointCloud& cloud,
                               const estimate::PointEstimates& estimates,
                               const std::vector<io::PlyColumn>& extra_columns = {});

}  // namespace primesh::exporter

#endif  // PRIMESH_EXPORT_ESTIMATES_PLY_H_
