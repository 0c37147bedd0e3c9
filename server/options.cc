#include "server/options.h"

#include "absl/strings/str_cat.h"

namespace primesh::server {

absl::StatusOr<pipeline::ReconstructOptions> ToLibraryOptions(const v1::ReconstructionOptions& in) {
  pipeline::ReconstructOptions out;
  if (in.has_seed()) out.seed = in.seed();
  if (in.has_threads() && in.threads() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("options.threads = ", in.threads(), ": expected 0 (the server's) or more"));
  }
  const v1::EstimateOptions& e = in.estimate();
  estimate::EstimateOptions& eo = out.estimate;
  if (e.has_initial_neighbors()) eo.initial_neighbors = e.initial_neighbors();
  if (e.has_growth()) eo.growth = e.growth();
  if (e.has_max_level()) eo.max_level = e.max_level();
  if (e.has_max_eigenvalue_ratio()) eo.max_eigenvalue_ratio = e.max_eigenvalue_ratio();
  if (e.has_min_level_neighbors()) eo.min_level_neighbors = e.min_level_neighbors();
  if (e.has_min_planarity()) eo.min_planarity = e.min_planarity();
  if (e.has_min_normal_agreement()) eo.min_normal_agreement = e.min_normal_agreement();
  if (e.has_noise_radius_factor()) eo.noise_radius_factor = e.noise_radius_factor();
  if (e.has_smoothing_radius_factor()) eo.smoothing_radius_factor = e.smoothing_radius_factor();
  if (e.has_reciprocity_ratio()) eo.reciprocity_ratio = e.reciprocity_ratio();
  switch (e.orientation()) {
    case v1::EstimateOptions::NORMAL_ORIENTATION_UNSPECIFIED:
    case v1::EstimateOptions::AUTO:
      eo.orientation = estimate::NormalOrientation::kAuto;
      break;
    case v1::EstimateOptions::TOWARDS_VIEWPOINT:
      eo.orientation = estimate::NormalOrientation::kTowardsViewpoint;
      break;
    case v1::EstimateOptions::PROPAGATE:
      eo.orientation = estimate::NormalOrientation::kPropagate;
      break;
    case v1::EstimateOptions::NONE:
      eo.orientation = estimate::NormalOrientation::kNone;
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("options.estimate.orientation = ", static_cast<int>(e.orientation()),
                       ": not a NormalOrientation"));
  }
  if (e.viewpoint_size() != 0) {
    if (e.viewpoint_size() != 3) {
      return absl::InvalidArgumentError(absl::StrCat(
          "options.estimate.viewpoint: expected 3 values (x, y, z), got ", e.viewpoint_size()));
    }
    eo.viewpoint = Eigen::Vector3d(e.viewpoint(0), e.viewpoint(1), e.viewpoint(2));
  }
  const v1::DetectOptions& d = in.detect();
  detect::DetectOptions& dopt = out.detect;
  if (d.has_sigma_factor()) dopt.sigma_factor = d.sigma_factor();
  if (d.has_min_sigma_fraction_of_radius()) {
    dopt.min_sigma_fraction_of_radius = d.min_sigma_fraction_of_radius();
  }
  if (d.has_max_normal_deviation_degrees()) {
    dopt.max_normal_deviation_degrees = d.max_normal_deviation_degrees();
  }
  if (d.has_probability()) dopt.probability = d.probability();
  if (d.has_min_support()) dopt.min_support = d.min_support();
  if (d.has_bitmap_cell_factor()) dopt.bitmap_cell_factor = d.bitmap_cell_factor();
  if (d.has_simpler_shape_support_ratio()) {
    dopt.simpler_shape_support_ratio = d.simpler_shape_support_ratio();
  }
  if (d.has_redundant_support_ratio()) dopt.redundant_support_ratio = d.redundant_support_ratio();
  if (d.has_planes()) dopt.planes = d.planes();
  if (d.has_spheres()) dopt.spheres = d.spheres();
  if (d.has_cylinders()) dopt.cylinders = d.cylinders();
  if (d.has_cones()) dopt.cones = d.cones();
  if (d.has_tori()) dopt.tori = d.tori();
  if (d.has_candidates_per_round()) dopt.candidates_per_round = d.candidates_per_round();
  const v1::BoundaryOptions& b = in.boundary();
  boundary::BoundaryOptions& bo = out.boundary;
  if (b.has_neighbor_radius_factor()) bo.neighbor_radius_factor = b.neighbor_radius_factor();
  if (b.has_sectors()) bo.sectors = b.sectors();
  if (b.has_min_empty_adjacent_sectors()) {
    bo.min_empty_adjacent_sectors = b.min_empty_adjacent_sectors();
  }
  if (b.has_prune_radius_factor()) bo.prune_radius_factor = b.prune_radius_factor();
  if (b.has_smoothing_neighbors()) bo.smoothing_neighbors = b.smoothing_neighbors();
  if (b.has_graph_neighbors()) bo.graph_neighbors = b.graph_neighbors();
  if (b.has_link_radius_factor()) bo.link_radius_factor = b.link_radius_factor();
  if (b.has_loop_seeds()) bo.loop_seeds = b.loop_seeds();
  if (b.has_min_loop_points()) bo.min_loop_points = b.min_loop_points();
  const v1::OptimizeOptions& o = in.optimize();
  optimize::OptimizeOptions& oo = out.optimize;
  if (o.has_iterations()) oo.iterations = o.iterations();
  if (o.has_laplacian_sigma_factor()) oo.laplacian_sigma_factor = o.laplacian_sigma_factor();
  if (o.has_primitive_sigma_factor()) oo.primitive_sigma_factor = o.primitive_sigma_factor();
  if (o.has_intersection_radius_factor()) {
    oo.intersection_radius_factor = o.intersection_radius_factor();
  }
  if (o.has_relabel_every()) oo.relabel_every = o.relabel_every();
  // The library names the field ("estimate: EstimateOptions.growth = 0.5: expected …").
  if (absl::Status s = out.Validate(); !s.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("options.", s.message()));
  }
  return out;
}

}  // namespace primesh::server
