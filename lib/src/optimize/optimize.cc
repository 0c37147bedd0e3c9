#include "primesh/optimize/optimize.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "problem.h"
#include "shared_runs.h"

namespace primesh::optimize {
namespace {

using Points = std::vector<Eigen::Vector3d>;

double Dot(const Points& a, const Points& b) {
  double s = 0.0;
  for (size_t i = 0; i < a.size(); ++i) s += a[i].dot(b[i]);
  return s;
}

Points Step(const Points& x, double alpha, const Points& d) {
  Points y(x.size());
  for (size_t i = 0; i < x.size(); ++i) y[i] = x[i] + alpha * d[i];
  return y;
}

// Newton–Raphson on φ(α) = E(x + α·d): φ' from the gradient, φ'' from its finite difference
// along d; then halving until the energy decreases, so that it never goes up. Returns the step
// taken (0 when none lowers the energy) and leaves the new energy and gradient in `energy` and
// `gradient`.
double LineSearch(const internal::Problem& problem, const Points& x, const Points& d,
                  double& energy, Points& gradient, double scale) {
  const double d_norm = std::sqrt(Dot(d, d));
  if (!(d_norm > 0.0)) return 0.0;
  const double h = 1e-4 * scale / d_norm;
  double alpha = 0.0;
  Points g;
  for (int newton = 0; newton < 4; ++newton) {
    problem.Energy(Step(x, alpha, d), &g);
    const double slope = Dot(g, d);
    problem.Energy(Step(x, alpha + h, d), &g);
    const double curvature = (Dot(g, d) - slope) / h;
    if (!(curvature > 0.0)) break;
    const double next = alpha - slope / curvature;
    if (!std::isfinite(next)) break;
    const bool converged = std::abs(next - alpha) <= 1e-3 * std::abs(next);
    alpha = next;
    if (converged) break;
  }
  if (!(alpha > 0.0)) alpha = h;
  for (int halving = 0; halving < 30; ++halving, alpha *= 0.5) {
    Points trial_gradient;
    const double trial = problem.Energy(Step(x, alpha, d), &trial_gradient);
    if (trial < energy) {
      energy = trial;
      gradient = std::move(trial_gradient);
      return alpha;
    }
  }
  return 0.0;
}

}  // namespace

std::string_view PointKindName(PointKind kind) {
  switch (kind) {
    case PointKind::kRegular:
      return "regular";
    case PointKind::kIntersection:
      return "intersection";
    case PointKind::kCorner:
      return "corner";
  }
  return "regular";
}

absl::Status OptimizeOptions::Validate() const {
  if (iterations < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("iterations must be non-negative, got ", iterations));
  }
  if (relabel_every < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("relabel_every must be at least 1, got ", relabel_every));
  }
  for (const auto& [name, value] :
       {std::pair<const char*, double>{"laplacian_sigma_factor", laplacian_sigma_factor},
        {"primitive_sigma_factor", primitive_sigma_factor},
        {"intersection_radius_factor", intersection_radius_factor}}) {
    if (!(value > 0.0) || !std::isfinite(value)) {
      return absl::InvalidArgumentError(absl::StrCat(name, " must be positive, got ", value));
    }
  }
  return absl::OkStatus();
}

absl::StatusOr<OptimizedCurves> OptimizeBoundaries(const cloud::PointCloud& cloud,
                                                   const estimate::PointEstimates& estimates,
                                                   const detect::Detection& detection,
                                                   const boundary::BoundaryCurves& loops,
                                                   const OptimizeOptions& options,
                                                   RunContext& context) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (estimates.radius.size() != cloud.size() || detection.labels.size() != cloud.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "estimates and labels must have one entry per point (", cloud.size(), " points, ",
        estimates.radius.size(), " estimates, ", detection.labels.size(), " labels)"));
  }
  for (const boundary::BoundaryLoop& loop : loops.loops) {
    if (loop.primitive < 0 || loop.primitive >= static_cast<int>(detection.primitives.size()) ||
        loop.points.size() < 3 || loop.radius.size() != loop.points.size()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "a loop of primitive ", loop.primitive, " with ", loop.points.size(),
          " points does not belong to the ", detection.primitives.size(), " primitives"));
    }
  }
  internal::Problem problem(cloud, estimates, detection, loops, options);
  OptimizedCurves out;
  double scale = 0.0;
  for (const boundary::BoundaryLoop& loop : loops.loops) {
    for (float r : loop.radius) scale = std::max<double>(scale, r);
  }
  problem.Relabel();
  Points gradient;
  double energy = problem.Energy(problem.x(), &gradient);
  out.energy.push_back(energy);
  Points direction(gradient.size());
  for (size_t i = 0; i < gradient.size(); ++i) direction[i] = -gradient[i];
  for (int iteration = 0; iteration < options.iterations && problem.size() > 0; ++iteration) {
    if (absl::Status s = context.Check(); !s.ok()) return s;
    if (iteration > 0 && iteration % options.relabel_every == 0) {
      problem.Relabel();
      out.relabeled_after.push_back(iteration);
      energy = problem.Energy(problem.x(), &gradient);
      for (size_t i = 0; i < gradient.size(); ++i) direction[i] = -gradient[i];
    }
    if (Dot(gradient, direction) >= 0.0) {
      for (size_t i = 0; i < gradient.size(); ++i) direction[i] = -gradient[i];
    }
    const Points previous_gradient = gradient;
    const double alpha = LineSearch(problem, problem.x(), direction, energy, gradient, scale);
    if (alpha > 0.0) problem.x() = Step(problem.x(), alpha, direction);
    out.energy.push_back(energy);
    context.ReportProgress("optimize", (iteration + 1.0) / options.iterations);
    if (alpha == 0.0) break;  // no step lowers the energy: converged
    // Polak–Ribière, restarted when it would turn uphill.
    const double beta =
        std::max(0.0, (Dot(gradient, gradient) - Dot(gradient, previous_gradient)) /
                          std::max(Dot(previous_gradient, previous_gradient), 1e-300));
    for (size_t i = 0; i < gradient.size(); ++i) {
      direction[i] = -gradient[i] + beta * direction[i];
    }
  }
  out.shared_points = problem.SnapToEdges();
  out.curves = problem.TakeCurves();
  out.shared_points +=
      internal::ShareRuns(out.curves, detection, options.intersection_radius_factor * scale);
  context.ReportProgress("optimize", 1.0);
  return out;
}

}  // namespace primesh::optimize
