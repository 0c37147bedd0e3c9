#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"
#include "primesh/detect/efficient_ransac.h"

namespace primesh::detect {

absl::Status DetectOptions::Validate() const {
  auto bad = [](std::string_view field, auto value, std::string_view expected) {
    return absl::InvalidArgumentError(
        absl::StrCat("DetectOptions.", Absl(field), " = ", value, ": expected ", Absl(expected)));
  };
  if (!(sigma_factor > 0.0 && sigma_factor <= 100.0)) {
    return bad("sigma_factor", sigma_factor, "in (0, 100]");
  }
  if (!(min_sigma_fraction_of_radius >= 0.0 && min_sigma_fraction_of_radius <= 10.0)) {
    return bad("min_sigma_fraction_of_radius", min_sigma_fraction_of_radius, "in [0, 10]");
  }
  if (!(max_normal_deviation_degrees > 0.0 && max_normal_deviation_degrees <= 90.0)) {
    return bad("max_normal_deviation_degrees", max_normal_deviation_degrees, "in (0, 90]");
  }
  if (!(probability > 0.0 && probability < 1.0)) {
    return bad("probability", probability, "in (0, 1)");
  }
  if (!(bitmap_cell_factor > 0.0 && bitmap_cell_factor <= 1000.0)) {
    return bad("bitmap_cell_factor", bitmap_cell_factor, "in (0, 1000]");
  }
  if (!(simpler_shape_support_ratio > 0.0 && simpler_shape_support_ratio <= 1.0)) {
    return bad("simpler_shape_support_ratio", simpler_shape_support_ratio, "in (0, 1]");
  }
  if (!(redundant_support_ratio > 0.0 && redundant_support_ratio <= 1.0)) {
    return bad("redundant_support_ratio", redundant_support_ratio, "in (0, 1]");
  }
  if (!(planes || spheres || cylinders || cones || tori)) {
    return absl::InvalidArgumentError("DetectOptions: every shape type is disabled");
  }
  if (candidates_per_round < 1 || candidates_per_round > 100000) {
    return bad("candidates_per_round", candidates_per_round, "1 to 100000");
  }
  return absl::OkStatus();
}

}  // namespace primesh::detect
