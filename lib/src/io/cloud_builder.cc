#include "cloud_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"

namespace primesh::io::internal {
namespace {

// Coordinates beyond float's range cannot be stored and count as non-finite.
constexpr double kFloatMax = std::numeric_limits<float>::max();

int Role(std::string_view name, std::initializer_list<std::string_view> aliases) {
  const std::string lower = absl::AsciiStrToLower(std::string(name));
  int i = 0;
  for (std::string_view a : aliases) {
    if (lower == a) return i;
    ++i;
  }
  return -1;
}

}  // namespace

CloudBuilder::CloudBuilder(std::vector<std::string> fields, uint64_t max_points)
    : fields_(std::move(fields)), max_points_(max_points) {
  for (int f = 0; f < static_cast<int>(fields_.size()); ++f) {
    const std::string& name = fields_[f];
    auto take = [&](int(&slots)[3], int role) {
      if (role < 0) return false;
      role %= 3;
      if (slots[role] >= 0) return false;  // a second "x" is kept as an attribute
      slots[role] = f;
      return true;
    };
    if (take(xyz_, Role(name, {"x", "y", "z"}))) continue;
    if (take(normal_, Role(name, {"nx", "ny", "nz", "normal_x", "normal_y", "normal_z"}))) continue;
    if (take(color_, Role(name, {"red", "green", "blue", "r", "g", "b", "diffuse_red",
                                 "diffuse_green", "diffuse_blue"}))) {
      continue;
    }
    attribute_fields_.push_back(f);
  }
  // A partial normal or colour triple is kept as attributes rather than half-filled.
  auto demote = [&](int(&slots)[3]) {
    if (std::all_of(std::begin(slots), std::end(slots), [](int s) { return s >= 0; })) return;
    for (int& s : slots) {
      if (s >= 0) attribute_fields_.push_back(s);
      s = -1;
    }
  };
  demote(normal_);
  demote(color_);
  std::sort(attribute_fields_.begin(), attribute_fields_.end());
  for (int f : attribute_fields_) result_.cloud.attributes.push_back({fields_[f], {}});
}

absl::Status CloudBuilder::CheckFields() const {
  static constexpr const char* kAxis[] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    if (xyz_[a] < 0) {
      return absl::InvalidArgumentError(absl::StrCat("no '", kAxis[a], "' field among the ",
                                                     fields_.size(), " fields of a point"));
    }
  }
  return absl::OkStatus();
}

absl::Status CloudBuilder::Reserve(uint64_t count) {
  if (count > max_points_) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the file holds ", count, " points, more than the limit of ", max_points_));
  }
  result_.cloud.positions.reserve(count);
  if (normal_[0] >= 0) result_.cloud.normals.reserve(count);
  if (color_[0] >= 0) result_.cloud.colors.reserve(count);
  for (auto& a : result_.cloud.attributes) a.values.reserve(count);
  return absl::OkStatus();
}

absl::Status CloudBuilder::Add(std::span<const double> row) {
  if (row.size() != fields_.size() || xyz_[2] < 0) {
    return absl::InternalError(absl::StrCat("a row of ", row.size(), " values for ", fields_.size(),
                                            " fields (reader bug)"));
  }
  const double x = row[xyz_[0]], y = row[xyz_[1]], z = row[xyz_[2]];
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z) || std::abs(x) > kFloatMax ||
      std::abs(y) > kFloatMax || std::abs(z) > kFloatMax) {
    ++result_.dropped;
    return absl::OkStatus();
  }
  if (result_.cloud.positions.size() >= max_points_) {
    return absl::ResourceExhaustedError(
        absl::StrCat("the file holds more than the limit of ", max_points_, " points"));
  }
  cloud::PointCloud& c = result_.cloud;
  c.positions.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
  if (normal_[0] >= 0) {
    // Normalised in double: a component beyond float's range must not overflow the conversion.
    const Eigen::Vector3d n(row[normal_[0]], row[normal_[1]], row[normal_[2]]);
    const double norm = n.norm();
    c.normals.push_back(std::isfinite(norm) && norm > 0 ? Eigen::Vector3f((n / norm).cast<float>())
                                                        : Eigen::Vector3f::Zero());
  }
  if (color_[0] >= 0) {
    std::array<uint8_t, 3> rgb;
    for (int i = 0; i < 3; ++i) {
      const double v = row[color_[i]];
      rgb[i] = std::isfinite(v) ? static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 255.0))) : 0;
    }
    c.colors.push_back(rgb);
  }
  for (size_t a = 0; a < attribute_fields_.size(); ++a) {
    c.attributes[a].values.push_back(row[attribute_fields_[a]]);
  }
  return absl::OkStatus();
}

ReadResult CloudBuilder::Finish(Format format, std::string encoding) && {
  result_.format = format;
  result_.encoding = std::move(encoding);
  result_.attributes = fields_;
  return std::move(result_);
}

}  // namespace primesh::io::internal
