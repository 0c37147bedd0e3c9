#include "absl/strings/str_cat.h"
#include "primesh/core/absl_compat.h"
#include "primesh/estimate/estimate.h"

namespace primesh::estimate {

absl::Status EstimateOptions::Validate() const {
  auto bad = [](std::string_view field, auto value, std::string_view expected) {
    return absl::InvalidArgumentError(
        absl::StrCat("EstimateOptions.", Absl(field), " = ", value, ": expected ", Absl(expected)));
  };
  if (initial_neighbors < 3 || initial_neighbors > 1000) {
    return bad("initial_neighbors", initial_neighbors, "3 to 1000");
  }
  if (!(growth > 1.0 && growth <= 4.0)) return bad("growth", growth, "in (1, 4]");
  if (max_level < 1 || max_level > 30) return bad("max_level", max_level, "1 to 30");
  if (!(max_eigenvalue_ratio > 0.0 && max_eigenvalue_ratio <= 1.0)) {
    return bad("max_eigenvalue_ratio", max_eigenvalue_ratio, "in (0, 1]");
  }
  if (min_level_neighbors < 3 || min_level_neighbors > 10000) {
    return bad("min_level_neighbors", min_level_neighbors, "3 to 10000");
  }
  if (!(min_planarity >= 0.0 && min_planarity < 1.0)) {
    return bad("min_planarity", min_planarity, "in [0, 1)");
  }
  if (!(min_normal_agreement >= 0.0 && min_normal_agreement < 1.0)) {
    return bad("min_normal_agreement", min_normal_agreement, "in [0, 1)");
  }
  if (!(noise_radius_factor >= 1.0 && noise_radius_factor <= 10.0)) {
    return bad("noise_radius_factor", noise_radius_factor, "in [1, 10]");
  }
  if (!(smoothing_radius_factor >= 0.0 && smoothing_radius_factor <= 10.0)) {
    return bad("smoothing_radius_factor", smoothing_radius_factor, "in [0, 10] (0 = no smoothing)");
  }
  if (!(reciprocity_ratio == 0.0 || (reciprocity_ratio > 1.0 && reciprocity_ratio < 1e6))) {
    return bad("reciprocity_ratio", reciprocity_ratio, "0 (off) or above 1");
  }
  if (!(max_offset_sigmas == 0.0 || (max_offset_sigmas >= 1.0 && max_offset_sigmas <= 1000.0))) {
    return bad("max_offset_sigmas", max_offset_sigmas, "0 (off) or in [1, 1000]");
  }
  if (!(adopt_converged_fraction >= 0.0 && adopt_converged_fraction <= 1.0)) {
    return bad("adopt_converged_fraction", adopt_converged_fraction, "in [0, 1] (0 = off)");
  }
  if (viewpoint && !viewpoint->allFinite()) {
    return absl::InvalidArgumentError("EstimateOptions.viewpoint: not finite");
  }
  return absl::OkStatus();
}

}  // namespace primesh::estimate
