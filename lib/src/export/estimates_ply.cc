#include "primesh/export/estimates_ply.h"

#include "absl/strings/str_cat.h"

namespace primesh::exporter {
namespace {

// The `component` coordinate of each vector, as its own column.
std::vector<float> Component(const std::vector<Eigen::Vector3f>& v, int component) {
  std::vector<float> out(v.size());
  for (size_t i = 0; i < v.size(); ++i) out[i] = v[i][component];
  return out;
}

}  // namespace

absl::Status WriteEstimatesPly(const std::string& path, const cloud::PointCloud& cloud,
                               const estimate::PointEstimates& estimates,
                               const std::vector<io::PlyColumn>& extra_columns) {
  const size_t n = cloud.size();
  if (estimates.radius.size() != n || estimates.sigma.size() != n ||
      estimates.normals.size() != n || estimates.outlier.size() != n) {
    return absl::InvalidArgumentError(
        absl::StrCat("estimates for ", estimates.radius.size(), " points, cloud of ", n));
  }
  const std::vector<float> x = Component(cloud.positions, 0), y = Component(cloud.positions, 1),
                           z = Component(cloud.positions, 2);
  const std::vector<float> nx = Component(estimates.normals, 0),
                           ny = Component(estimates.normals, 1),
                           nz = Component(estimates.normals, 2);
  std::vector<io::PlyColumn> columns = {
      {"x", std::span<const float>(x)},
      {"y", std::span<const float>(y)},
      {"z", std::span<const float>(z)},
      {"nx", std::span<const float>(nx)},
      {"ny", std::span<const float>(ny)},
      {"nz", std::span<const float>(nz)},
      {"radius", std::span<const float>(estimates.radius)},
      {"sigma", std::span<const float>(estimates.sigma)},
      {"outlier", std::span<const uint8_t>(estimates.outlier)},
  };
  columns.insert(columns.end(), extra_columns.begin(), extra_columns.end());
  return io::WritePlyVertices(path, columns);
}

}  // namespace primesh::exporter
