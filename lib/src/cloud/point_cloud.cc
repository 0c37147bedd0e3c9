#include "primesh/cloud/point_cloud.h"

#include <limits>

#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"

namespace primesh::cloud {
namespace {

template <typename T>
void FilterVector(const std::vector<bool>& keep, std::vector<T>& values) {
  if (values.empty()) return;
  size_t out = 0;
  for (size_t i = 0; i < values.size(); ++i) {
    if (keep[i]) values[out++] = values[i];
  }
  values.resize(out);
}

}  // namespace

const ScalarAttribute* PointCloud::FindAttribute(std::string_view name) const {
  for (const ScalarAttribute& a : attributes) {
    if (a.name == name) return &a;
  }
  return nullptr;
}

absl::Status PointCloud::Validate() const {
  const size_t n = positions.size();
  if (n > std::numeric_limits<uint32_t>::max()) {
    return absl::InvalidArgumentError(absl::StrCat("point cloud: ", n, " points exceed 2^32 - 1"));
  }
  auto check = [n](size_t size, std::string_view what) {
    if (size == 0 || size == n) return absl::OkStatus();
    return absl::InvalidArgumentError(
        absl::StrCat("point cloud: ", Absl(what), " has ", size, " entries for ", n, " points"));
  };
  if (absl::Status s = check(normals.size(), "normals"); !s.ok()) return s;
  if (absl::Status s = check(colors.size(), "colors"); !s.ok()) return s;
  for (const ScalarAttribute& a : attributes) {
    if (a.values.size() != n) {
      return absl::InvalidArgumentError(absl::StrCat("point cloud: attribute '", a.name, "' has ",
                                                     a.values.size(), " entries for ", n,
                                                     " points"));
    }
  }
  return absl::OkStatus();
}

Eigen::AlignedBox3f PointCloud::BoundingBox() const {
  Eigen::AlignedBox3f box;
  for (const Eigen::Vector3f& p : positions) box.extend(p);
  return box;
}

void PointCloud::Filter(const std::vector<bool>& keep) {
  FilterVector(keep, positions);
  FilterVector(keep, normals);
  FilterVector(keep, colors);
  for (ScalarAttribute& a : attributes) FilterVector(keep, a.values);
}

}  // namespace primesh::cloud
