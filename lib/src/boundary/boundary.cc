#include "primesh/boundary/boundary.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "absl/strings/str_cat.h"
#include "borrowed_holes.h"
#include "candidates.h"
#include "loops.h"
#include "outline.h"
#include "primesh/cloud/kd_tree.h"
#include "primesh/core/parallel.h"
#include "primesh/core/random.h"

namespace primesh::boundary {
namespace {

// The fallback outline's grid cell, in median ε_k: detection's connectivity bitmap uses 2.
constexpr double kOutlineCellFactor = 2.0;

// Whether the loop winds once round a periodic direction of the shape's parameter domain (a
// cylinder's or cone's angle, a torus's either angle, a sphere's longitude).
bool Winds(const detect::Shape& shape, const std::vector<Eigen::Vector3d>& points) {
  const Eigen::Vector2d periods = detect::DomainPeriods(shape);
  for (int axis = 0; axis < 2; ++axis) {
    const double period = periods[axis];
    if (!(period > 0.0)) continue;
    double total = 0.0;
    for (size_t k = 0; k < points.size(); ++k) {
      const double a = detect::Parameterize(shape, points[k])[axis];
      const double b = detect::Parameterize(shape, points[(k + 1) % points.size()])[axis];
      total += std::remainder(b - a, period);
    }
    if (std::abs(total) > 0.5 * period) return true;
  }
  return false;
}

// Outer when the loop, which has its shape's points on its left, runs counter-clockwise about
// the shape's normal at its centroid; a loop that winds round the shape bounds a band: outer.
bool IsOuter(const detect::Shape& shape, const std::vector<Eigen::Vector3d>& points) {
  if (Winds(shape, points)) return true;
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) c += p;
  c /= static_cast<double>(points.size());
  const Eigen::Vector3d n = detect::NormalAt(shape, c);
  double area = 0.0;
  for (size_t k = 0; k < points.size(); ++k) {
    area += (points[k] - c).cross(points[(k + 1) % points.size()] - c).dot(n);
  }
  return area > 0.0;
}

// The fallback of a plane, a cylinder or a cone whose candidates close no outer loop
// (internal::PlaneOutline, CylinderOutline, ConeOutline; none for other shapes); each loop point
// carries the ε and σ of the data point nearest to it, as a candidate carries its own.
std::vector<BoundaryLoop> OutlineLoops(const detect::Shape& shape,
                                       const internal::ShapePoints& points, int32_t primitive,
                                       const BoundaryOptions& options) {
  if (points.size() == 0) return {};
  std::vector<internal::OutlineLoop> outline;
  if (const auto* plane = std::get_if<detect::Plane>(&shape)) {
    outline = internal::PlaneOutline(*plane, points, kOutlineCellFactor, options.min_loop_points);
  } else if (const auto* cylinder = std::get_if<detect::Cylinder>(&shape)) {
    outline =
        internal::CylinderOutline(*cylinder, points, kOutlineCellFactor, options.min_loop_points);
  } else if (const auto* cone = std::get_if<detect::Cone>(&shape)) {
    outline = internal::ConeOutline(*cone, points, kOutlineCellFactor, options.min_loop_points);
  }
  if (outline.empty()) return {};
  std::vector<Eigen::Vector3f> positions(points.size());
  for (size_t k = 0; k < points.size(); ++k) positions[k] = points.position[k].cast<float>();
  const cloud::KdTree tree(positions);
  std::vector<cloud::Neighbor> nearest;
  std::vector<BoundaryLoop> loops;
  for (internal::OutlineLoop& o : outline) {
    BoundaryLoop loop{.primitive = primitive,
                      .outer = o.outer,
                      .points = std::move(o.points),
                      .radius = {},
                      .sigma = {}};
    for (const Eigen::Vector3d& p : loop.points) {
      tree.Knn(p.cast<float>(), 1, nearest);
      loop.radius.push_back(points.radius[nearest[0].index]);
      loop.sigma.push_back(points.sigma[nearest[0].index]);
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

std::vector<BoundaryLoop> LoopsOf(const cloud::PointCloud& cloud,
                                  const estimate::PointEstimates& estimates,
                                  const detect::Detection& detection, int32_t primitive,
                                  const BoundaryOptions& options, size_t* candidates,
                                  size_t* pruned) {
  const detect::Shape& shape = detection.primitives[primitive].shape;
  const internal::ShapePoints points =
      internal::ProjectOntoShape(shape, cloud, estimates, detection.labels, primitive);
  const internal::CandidateSet set = internal::FindCandidates(shape, points, options);
  *candidates = set.candidates.size();
  *pruned = set.pruned;
  RandomStream rng(options.seed, "boundary.loops", static_cast<uint64_t>(primitive));
  std::vector<BoundaryLoop> loops;
  for (const std::vector<uint32_t>& order : internal::TraceLoops(
           set.candidates, internal::LinkCandidates(set.candidates, options), options, rng)) {
    BoundaryLoop loop;
    loop.primitive = primitive;
    for (uint32_t c : order) {
      loop.points.push_back(set.candidates[c].position);
      loop.radius.push_back(set.candidates[c].radius);
      loop.sigma.push_back(set.candidates[c].sigma);
    }
    loop.outer = IsOuter(shape, loop.points);
    loops.push_back(std::move(loop));
  }
  // Without an outer loop a shape has no region (holes alone bound nothing).
  const bool outer =
      std::any_of(loops.begin(), loops.end(), [](const BoundaryLoop& l) { return l.outer; });
  if (!outer) {
    std::vector<BoundaryLoop> outline = OutlineLoops(shape, points, primitive, options);
    if (!outline.empty()) loops = std::move(outline);
  }
  return loops;
}

}  // namespace

absl::Status BoundaryOptions::Validate() const {
  auto positive = [](const char* name, double v) -> absl::Status {
    if (!(v > 0.0) || !std::isfinite(v)) {
      return absl::InvalidArgumentError(absl::StrCat(name, " must be positive, got ", v));
    }
    return absl::OkStatus();
  };
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"neighbor_radius_factor", neighbor_radius_factor},
        {"prune_radius_factor", prune_radius_factor},
        {"link_radius_factor", link_radius_factor}}) {
    if (absl::Status s = positive(name, value); !s.ok()) return s;
  }
  if (sectors < 3 || sectors > 64) {
    return absl::InvalidArgumentError(absl::StrCat("sectors must be in [3, 64], got ", sectors));
  }
  if (min_empty_adjacent_sectors < 1 || min_empty_adjacent_sectors >= sectors) {
    return absl::InvalidArgumentError(absl::StrCat(
        "min_empty_adjacent_sectors must be in [1, sectors), got ", min_empty_adjacent_sectors));
  }
  for (const auto& [name, value] :
       {std::pair<const char*, int>{"smoothing_neighbors", smoothing_neighbors},
        {"graph_neighbors", graph_neighbors},
        {"loop_seeds", loop_seeds},
        {"min_loop_points", min_loop_points}}) {
    if (value < 1) {
      return absl::InvalidArgumentError(absl::StrCat(name, " must be at least 1, got ", value));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<BoundaryCurves> FindBoundaries(const cloud::PointCloud& cloud,
                                              const estimate::PointEstimates& estimates,
                                              const detect::Detection& detection,
                                              const BoundaryOptions& options, RunContext& context) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (estimates.radius.size() != cloud.size() || estimates.sigma.size() != cloud.size() ||
      detection.labels.size() != cloud.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "estimates and labels must have one entry per point (", cloud.size(), " points, ",
        estimates.radius.size(), " estimates, ", detection.labels.size(), " labels)"));
  }
  const size_t shapes = detection.primitives.size();
  std::vector<std::vector<BoundaryLoop>> per_shape(shapes);
  std::vector<size_t> candidates(shapes, 0), pruned(shapes, 0);
  if (absl::Status s = ParallelFor(context, shapes, 1,
                                   [&](size_t begin, size_t end, size_t) {
                                     for (size_t i = begin; i < end; ++i) {
                                       per_shape[i] = LoopsOf(cloud, estimates, detection,
                                                              static_cast<int32_t>(i), options,
                                                              &candidates[i], &pruned[i]);
                                     }
                                   },
                                   {.stage = "boundary", .from = 0.0, .to = 1.0});
      !s.ok()) {
    return s;
  }
  std::vector<const BoundaryLoop*> curved;
  for (size_t i = 0; i < shapes; ++i) {
    if (std::holds_alternative<detect::Plane>(detection.primitives[i].shape)) continue;
    for (const BoundaryLoop& loop : per_shape[i]) curved.push_back(&loop);
  }
  // Only the planes' lists grow: `curved` points into the others'.
  for (size_t i = 0; i < shapes; ++i) {
    const auto* plane = std::get_if<detect::Plane>(&detection.primitives[i].shape);
    if (!plane) continue;
    for (BoundaryLoop& hole : internal::BorrowedHoles(*plane, static_cast<int32_t>(i), cloud,
                                                      detection.labels, per_shape[i], curved)) {
      per_shape[i].push_back(std::move(hole));
    }
  }
  BoundaryCurves out;
  for (size_t i = 0; i < shapes; ++i) {
    out.candidates += candidates[i];
    out.pruned += pruned[i];
    for (BoundaryLoop& loop : per_shape[i]) out.loops.push_back(std::move(loop));
  }
  return out;
}

}  // namespace primesh::boundary
