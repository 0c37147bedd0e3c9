// The point set every stage starts from: float positions, and optionally normals, colours, named
// scalar attributes and the viewpoint the scan was taken from.
//
//   PointCloud cloud;
//   cloud.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
//   cloud.attributes.push_back({"intensity", {0.5, 0.7, 0.1}});
//   PRIMESH_RETURN_IF_ERROR(cloud.Validate());
//   Eigen::AlignedBox3f box = cloud.BoundingBox();
#ifndef PRIMESH_CLOUD_POINT_CLOUD_H_
#define PRIMESH_CLOUD_POINT_CLOUD_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "Eigen/Core"
#include "Eigen/Geometry"
#include "absl/status/status.h"

namespace primesh::cloud {

// A named per-point scalar (intensity, GPS time, a segment index, …). Doubles hold every PLY, PCD
// and LAS scalar type without loss.
struct ScalarAttribute {
  std::string name;
  std::vector<double> values;
};

// Where the scanner stood: the origin of the rays and its orientation (PCD's VIEWPOINT).
struct Viewpoint {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// Invariant (checked by Validate()): every non-empty per-point array has positions.size() entries.
// Positions are in the input's units; point indices fit in uint32_t.
struct PointCloud {
  std::vector<Eigen::Vector3f> positions;
  std::vector<Eigen::Vector3f> normals;             // empty, or unit vectors per point
  std::vector<std::array<uint8_t, 3>> colors;       // empty, or RGB per point
  std::vector<ScalarAttribute> attributes;          // each of positions.size() values
  std::optional<Viewpoint> viewpoint;

  size_t size() const { return positions.size(); }
  bool empty() const { return positions.empty(); }
  bool has_normals() const { return !normals.empty(); }
  bool has_colors() const { return !colors.empty(); }

  // The attribute called `name`, or nullptr.
  const ScalarAttribute* FindAttribute(std::string_view name) const;

  // kInvalidArgument naming the array whose size differs from the positions', or a count beyond
  // uint32_t.
  absl::Status Validate() const;

  // The axis-aligned box of the positions (empty box for an empty cloud).
  Eigen::AlignedBox3f BoundingBox() const;

  // Keeps the points whose `keep` entry is true, in order, in every per-point array.
  void Filter(const std::vector<bool>& keep);
};

}  // namespace primesh::cloud

#endif  // PRIMESH_CLOUD_POINT_CLOUD_H_
