#include "primesh/pipeline/artifacts.h"

#include <filesystem>
#include <span>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "nlohmann/json.hpp"
#include "primesh/core/absl_compat.h"
#include "primesh/export/curves_json.h"
#include "primesh/export/estimates_ply.h"
#include "primesh/export/mesh_glb.h"
#include "primesh/export/mesh_obj.h"
#include "primesh/export/mesh_ply.h"
#include "primesh/export/primitives_json.h"
#include "primesh/io/write_file.h"

namespace primesh::pipeline {
namespace {

using Json = nlohmann::ordered_json;

std::string_view OrientationName(estimate::NormalOrientation o) {
  switch (o) {
    case estimate::NormalOrientation::kAuto:
      return "auto";
    case estimate::NormalOrientation::kTowardsViewpoint:
      return "towards_viewpoint";
    case estimate::NormalOrientation::kPropagate:
      return "propagate";
    case estimate::NormalOrientation::kNone:
      return "none";
  }
  return "auto";
}

Json EstimateOptionsJson(const estimate::EstimateOptions& o) {
  Json j = {{"initial_neighbors", o.initial_neighbors},
            {"growth", o.growth},
            {"max_level", o.max_level},
            {"max_eigenvalue_ratio", o.max_eigenvalue_ratio},
            {"min_level_neighbors", o.min_level_neighbors},
            {"min_planarity", o.min_planarity},
            {"min_normal_agreement", o.min_normal_agreement},
            {"noise_radius_factor", o.noise_radius_factor},
            {"smoothing_radius_factor", o.smoothing_radius_factor},
            {"reciprocity_ratio", o.reciprocity_ratio},
            {"orientation", OrientationName(o.orientation)}};
  j["viewpoint"] =
      o.viewpoint ? Json{o.viewpoint->x(), o.viewpoint->y(), o.viewpoint->z()} : Json(nullptr);
  return j;
}

Json DetectOptionsJson(const detect::DetectOptions& o) {
  return {{"sigma_factor", o.sigma_factor},
          {"min_sigma_fraction_of_radius", o.min_sigma_fraction_of_radius},
          {"max_normal_deviation_degrees", o.max_normal_deviation_degrees},
          {"probability", o.probability},
          {"min_support", o.min_support},
          {"bitmap_cell_factor", o.bitmap_cell_factor},
          {"simpler_shape_support_ratio", o.simpler_shape_support_ratio},
          {"redundant_support_ratio", o.redundant_support_ratio},
          {"planes", o.planes},
          {"spheres", o.spheres},
          {"cylinders", o.cylinders},
          {"cones", o.cones},
          {"tori", o.tori},
          {"candidates_per_round", o.candidates_per_round}};
}

Json BoundaryOptionsJson(const boundary::BoundaryOptions& o) {
  return {{"neighbor_radius_factor", o.neighbor_radius_factor},
          {"sectors", o.sectors},
          {"min_empty_adjacent_sectors", o.min_empty_adjacent_sectors},
          {"prune_radius_factor", o.prune_radius_factor},
          {"smoothing_neighbors", o.smoothing_neighbors},
          {"graph_neighbors", o.graph_neighbors},
          {"link_radius_factor", o.link_radius_factor},
          {"loop_seeds", o.loop_seeds},
          {"min_loop_points", o.min_loop_points}};
}

Json OptimizeOptionsJson(const optimize::OptimizeOptions& o) {
  return {{"iterations", o.iterations},
          {"laplacian_sigma_factor", o.laplacian_sigma_factor},
          {"primitive_sigma_factor", o.primitive_sigma_factor},
          {"intersection_radius_factor", o.intersection_radius_factor},
          {"relabel_every", o.relabel_every}};
}

Json MeshOptionsJson(const mesh::MeshOptions& o) {
  return {{"min_angle_degrees", o.min_angle_degrees},
          {"max_edge_fraction", o.max_edge_fraction},
          {"chordal_tolerance_fraction", o.chordal_tolerance_fraction},
          {"curve_simplify_factor", o.curve_simplify_factor},
          {"zip_tolerance_fraction", o.zip_tolerance_fraction},
          {"max_vertices_per_region", o.max_vertices_per_region},
          {"planes", o.planes},
          {"spheres", o.spheres},
          {"cylinders", o.cylinders},
          {"cones", o.cones},
          {"tori", o.tori}};
}

Json MeshChecksJson(const mesh::MeshChecks& c) {
  return {{"boundary_edges", c.boundary_edges},
          {"non_manifold_edges", c.non_manifold_edges},
          {"non_manifold_vertices", c.non_manifold_vertices},
          {"degenerate_faces", c.degenerate_faces},
          {"self_intersections", c.self_intersections},
          {"inconsistent_edges", c.inconsistent_edges},
          {"crack_edges", c.crack_edges},
          {"components", c.components},
          {"edge_manifold", c.edge_manifold},
          {"vertex_manifold", c.vertex_manifold},
          {"consistently_oriented", c.consistently_oriented},
          {"closed", c.closed},
          {"watertight", c.watertight},
          {"self_intersection_checked", c.self_intersection_checked}};
}

// The mesh files WriteArtifacts writes for `outputs`, in writing order.
std::vector<std::string_view> MeshFiles(const mesh::MeshResult& m, const MeshOutputs& outputs) {
  std::vector<std::string_view> files;
  if (m.mesh.faces.empty()) return files;
  if (outputs.ply) files.push_back(kMeshPlyFile);
  if (outputs.drc) files.push_back(kMeshDrcFile);
  if (outputs.glb) files.push_back(kMeshGlbFile);
  if (outputs.obj) files.push_back(kMeshObjFile);
  return files;
}

std::string InDir(const std::string& dir, std::string_view file) {
  return (std::filesystem::path(dir) / file).string();
}

}  // namespace

absl::StatusOr<MeshOutputs> ParseMeshFormats(std::string_view list) {
  MeshOutputs outputs;
  outputs.ply = outputs.drc = outputs.glb = outputs.obj = false;
  for (absl::string_view value : absl::StrSplit(Absl(list), ',')) {
    if (value == "ply") {
      outputs.ply = true;
    } else if (value == "drc") {
      outputs.drc = true;
    } else if (value == "glb") {
      outputs.glb = true;
    } else if (value == "obj") {
      outputs.obj = true;
    } else {
      return absl::InvalidArgumentError(
          absl::StrCat("unknown mesh format '", value, "' (expected ply, drc, glb or obj)"));
    }
  }
  return outputs;
}

std::string ReportJson(const ReportInput& input, const ReconstructOptions& options, int threads,
                       const Reconstruction& r, const MeshOutputs& outputs) {
  const mesh::MeshResult& m = r.mesh;
  Json files = Json::array();
  for (std::string_view f : MeshFiles(m, outputs)) files.push_back(f);
  Json timings = Json::object();
  for (const StageTiming& t : r.timings) timings[t.stage] = t.seconds;
  timings["total"] = r.total_seconds;
  Json report = {
      {"input", {{"file", input.file}, {"format", input.format}, {"encoding", input.encoding}}},
      {"points",
       {{"read", input.points},
        {"dropped", input.dropped},
        {"outliers", r.estimates.outlier_count()},
        {"adopted", r.estimates.adopted_count}}},
      {"shapes", r.detection.primitives.size()},
      {"curves", r.curves.curves.size()},
      {"timings_s", timings},
      {"threads", threads},
      {"seed", options.seed},
      {"detection",
       {{"min_support", r.detection.min_support},
        {"candidates_drawn", r.detection.candidates_drawn},
        {"replaced_by_simpler", r.detection.replaced_by_simpler},
        {"replaced_by_complex", r.detection.replaced_by_complex},
        {"fillets_added", r.detection.fillets_added},
        {"rejected_as_planes", r.detection.rejected_as_planes},
        {"rejected_as_sparse", r.detection.rejected_as_sparse},
        {"rejected_in_near_field", r.detection.rejected_in_near_field},
        {"redundant_removed", r.detection.redundant_removed},
        {"reassigned_points", r.detection.reassigned_points},
        {"claimed_outliers", r.detection.claimed_outliers}}},
      {"boundary", {{"candidates", r.loops.candidates}, {"pruned", r.loops.pruned}}},
      {"optimization",
       {{"iterations", r.curves.energy.empty() ? 0 : r.curves.energy.size() - 1},
        {"energy_initial", r.curves.energy.empty() ? 0.0 : r.curves.energy.front()},
        {"energy_final", r.curves.energy.empty() ? 0.0 : r.curves.energy.back()},
        {"shared_points", r.curves.shared_points}}},
      {"mesh",
       {{"vertices", m.mesh.vertices.size()},
        {"triangles", m.mesh.faces.size()},
        {"regions", m.regions},
        {"skipped_regions", m.skipped_regions},
        {"coarsened_regions", m.coarsened_regions},
        {"removed_faces", m.removed_faces},
        {"zipped_vertices", m.zipped_vertices},
        {"split_edges", m.split_edges},
        {"non_manifold_removed", m.non_manifold_removed},
        {"cut_edges", m.cut_edges},
        {"split_vertices", m.split_vertices},
        {"warnings", m.warnings},
        {"chordal_tolerance", m.chordal_tolerance},
        {"max_edge", m.max_edge},
        {"checks", MeshChecksJson(m.checks)},
        {"position_bits", outputs.draco.position_bits},
        {"files", std::move(files)}}},
      {"options",
       {{"estimate", EstimateOptionsJson(options.estimate)},
        {"detect", DetectOptionsJson(options.detect)},
        {"boundary", BoundaryOptionsJson(options.boundary)},
        {"optimize", OptimizeOptionsJson(options.optimize)},
        {"mesh", MeshOptionsJson(options.mesh)}}}};
  return report.dump(2) + "\n";
}

absl::Status WriteArtifacts(const std::string& dir, const ReportInput& input,
                            const ReconstructOptions& options, int threads,
                            const cloud::PointCloud& cloud, const Reconstruction& r,
                            const MeshOutputs& outputs) {
  if (absl::Status s = exporter::WriteEstimatesPly(
          InDir(dir, kLabelsFile), cloud, r.estimates,
          {{"primitive", std::span<const int32_t>(r.detection.labels)}});
      !s.ok()) {
    return s;
  }
  if (absl::Status s =
          exporter::WritePrimitivesJson(InDir(dir, kPrimitivesFile), r.detection.primitives);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = exporter::WriteCurvesJson(InDir(dir, kCurvesFile), r.curves.curves);
      !s.ok()) {
    return s;
  }
  for (std::string_view f : MeshFiles(r.mesh, outputs)) {
    const std::string path = InDir(dir, f);
    absl::Status s;
    if (f == kMeshPlyFile) {
      s = exporter::WriteMeshPly(path, r.mesh.mesh);
    } else if (f == kMeshDrcFile) {
      s = exporter::WriteMeshDrc(path, r.mesh.mesh, outputs.draco);
    } else if (f == kMeshGlbFile) {
      s = exporter::WriteMeshGlb(path, r.mesh.mesh, outputs.draco);
    } else {
      s = exporter::WriteMeshObj(path, r.mesh.mesh);
    }
    if (!s.ok()) return absl::Status(s.code(), absl::StrCat(Absl(f), ": ", s.message()));
  }
  return io::WriteFileAtomically(InDir(dir, kReportFile),
                                 ReportJson(input, options, threads, r, outputs));
}

}  // namespace primesh::pipeline
