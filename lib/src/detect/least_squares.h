// Internal to lib/src/detect: the damped Gauss–Newton (Levenberg–Marquardt) solver behind the
// shapes' least-squares refits, and the small geometric helpers they share.
//
//   struct SphereProblem {                  // residual i = |p_i − c| − r over x = (c, r)
//     bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* J) const;
//   };
//   LeastSquaresResult fit = MinimizeLeastSquares(SphereProblem{points}, x0);
//   if (!fit.converged || fit.reciprocal_condition < kMinReciprocalCondition) return nullopt;
//
// Our own solver rather than Eigen's unsupported LevenbergMarquardt: it is short, lets a trial
// step be refused (Evaluate returns false, e.g. a negative radius), reports the conditioning at
// the solution (the refits must tell a degenerate support from a good one) and treats a shrunk
// trust region as convergence, which noise-free data (cost ≈ 0) needs.
#ifndef PRIMESH_SRC_DETECT_LEAST_SQUARES_H_
#define PRIMESH_SRC_DETECT_LEAST_SQUARES_H_

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include "Eigen/Cholesky"
#include "Eigen/Core"
#include "Eigen/Eigenvalues"

namespace primesh::detect::internal {

struct LeastSquaresOptions {
  // Accepted steps at most. A well-posed refit from a RANSAC candidate needs 5–20.
  int max_iterations = 100;
  // Converged when the scaled step ‖D·δ‖ ≤ step_tolerance · (‖D·x‖ + step_tolerance), with D the
  // column norms of J (MINPACK's xtol). Scale-free only if x measures the shape rather than its
  // place: parameterise relative to the initial shape (x = offsets from it) and keep one length
  // of the shape's size in x (the radius), so that a small shape far from the origin converges
  // as tightly as one at it.
  double step_tolerance = 1e-10;
  // Converged when an accepted step lowers the cost by less than this fraction of it.
  double cost_tolerance = 1e-14;
  // Initial λ, relative to diag(JᵀJ) (Marquardt's scaling, so that λ is unit-free).
  double initial_damping = 1e-4;
};

struct LeastSquaresResult {
  Eigen::VectorXd x;
  double initial_cost = 0.0;  // ½‖r‖² at the start
  double final_cost = 0.0;    // ½‖r‖² at x
  int iterations = 0;         // accepted steps
  // A convergence test passed (false: iteration cap, a non-finite value or a start that could
  // not be evaluated).
  bool converged = false;
  // λ_min / λ_max of the column-normalised JᵀJ at x, in [0, 1]; ~0 when the support does not
  // determine the parameters (points on a circle for a sphere, on a line for a cylinder).
  double reciprocal_condition = 0.0;
};

// Below this reciprocal condition (a singular-value ratio of 1e-6 of the scaled Jacobian) a refit
// treats the problem as degenerate.
inline constexpr double kMinReciprocalCondition = 1e-12;

// JᵀJ by a symmetric rank update: half the products of a general one, and the refits' J has
// thousands of rows.
inline void Gram(const Eigen::MatrixXd& jacobian, Eigen::MatrixXd& jtj) {
  jtj.setZero(jacobian.cols(), jacobian.cols());
  jtj.selfadjointView<Eigen::Lower>().rankUpdate(jacobian.transpose());
  jtj.triangularView<Eigen::StrictlyUpper>() = jtj.transpose();
}

// Minimises ½‖r(x)‖² from x0. `problem` provides
//   bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* residuals,
//                 Eigen::MatrixXd* jacobian) const;
// filling the residuals (resized by the problem) and, when jacobian is not null, the m × n
// Jacobian ∂r/∂x; returning false refuses x (the step is then treated as a failed trial; at x0 the
// solve fails). Nielsen's λ update (gain ratio), Marquardt's diagonal scaling.
template <typename Problem>
LeastSquaresResult MinimizeLeastSquares(const Problem& problem, const Eigen::VectorXd& x0,
                                        const LeastSquaresOptions& options = {}) {
  LeastSquaresResult result;
  result.x = x0;
  const Eigen::Index n = x0.size();
  Eigen::VectorXd r, r_trial;
  Eigen::MatrixXd jacobian, jacobian_trial;
  auto finite = [](const auto& m) { return m.allFinite(); };
  if (!problem.Evaluate(result.x, &r, &jacobian) || !finite(r) || !finite(jacobian)) {
    return result;
  }
  double cost = 0.5 * r.squaredNorm();
  result.initial_cost = cost;
  double lambda = options.initial_damping;
  double nu = 2.0;
  Eigen::MatrixXd jtj(n, n);
  Eigen::VectorXd scale(n);
  bool converged = cost == 0.0;
  while (!converged && result.iterations < options.max_iterations) {
    Gram(jacobian, jtj);
    const Eigen::VectorXd gradient = jacobian.transpose() * r;
    // A column of zeros (a parameter with no effect) gets a tiny floor so that the damped system
    // stays solvable (its step is then 0); the conditioning check below reports the degeneracy.
    const double floor = std::max(jtj.diagonal().maxCoeff(), 1.0) * 1e-30;
    scale = jtj.diagonal().cwiseMax(floor);
    const Eigen::VectorXd d = scale.cwiseSqrt();
    bool accepted = false;
    // Each failed trial doubles ν, so λ exceeds any useful value after ~60 trials.
    for (int trial = 0; trial < 64 && !accepted && !converged; ++trial) {
      Eigen::MatrixXd damped = jtj;
      damped.diagonal() += lambda * scale;
      const Eigen::VectorXd step = damped.ldlt().solve(-gradient);
      if (!finite(step)) break;
      const double step_norm = d.cwiseProduct(step).norm();
      if (step_norm <=
          options.step_tolerance * (d.cwiseProduct(result.x).norm() + options.step_tolerance)) {
        converged = true;
        break;
      }
      const Eigen::VectorXd x_trial = result.x + step;
      // With its Jacobian: most trials are accepted (Nielsen's update keeps λ small), and an
      // accepted one would otherwise be evaluated twice.
      double cost_trial = std::numeric_limits<double>::infinity();
      if (problem.Evaluate(x_trial, &r_trial, &jacobian_trial) && finite(r_trial) &&
          finite(jacobian_trial)) {
        cost_trial = 0.5 * r_trial.squaredNorm();
      }
      // Predicted decrease of the linear model: ½ δᵀ(λ·D²·δ − g).
      const double predicted = 0.5 * step.dot(lambda * scale.cwiseProduct(step) - gradient);
      const double gain = (cost - cost_trial) / std::max(predicted, 1e-300);
      if (cost_trial < cost && gain > 0.0) {
        accepted = true;
        converged = cost - cost_trial <= options.cost_tolerance * cost || cost_trial == 0.0;
        result.x = x_trial;
        r.swap(r_trial);
        jacobian.swap(jacobian_trial);
        cost = cost_trial;
        ++result.iterations;
        lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
        nu = 2.0;
      } else {
        lambda *= nu;
        nu *= 2.0;
      }
    }
    if (!accepted && !converged) break;  // no step could be taken: a non-finite system
  }
  result.converged = converged;
  result.final_cost = cost;
  // Conditioning at the solution, scale-free through the column normalisation.
  Gram(jacobian, jtj);
  const Eigen::VectorXd inv_norm = jtj.diagonal().cwiseSqrt().cwiseMax(1e-300).cwiseInverse();
  const Eigen::MatrixXd normalised = inv_norm.asDiagonal() * jtj * inv_norm.asDiagonal();
  const Eigen::VectorXd eigenvalues =
      Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(normalised, Eigen::EigenvaluesOnly)
          .eigenvalues();
  if (eigenvalues.allFinite() && eigenvalues.maxCoeff() > 0.0) {
    result.reciprocal_condition = std::max(eigenvalues.minCoeff(), 0.0) / eigenvalues.maxCoeff();
  }
  return result;
}

// Central-difference Jacobian of residuals(x, r) (returning bool like Problem::Evaluate without
// the Jacobian), for problems whose analytic Jacobian is not worth writing. Parameter i is
// stepped by ∛ε · max(|x_i|, typical_scale[i]); typical_scale gives each parameter's size (a
// length for lengths, 1 for angles) so that parameters near zero are stepped sensibly. Inside
// Problem::Evaluate:
//   auto residuals = [&](const Eigen::VectorXd& y, Eigen::VectorXd* r) { ...; return true; };
//   if (!residuals(x, r)) return false;
//   return !jacobian || NumericJacobian(residuals, x, typical_scale, r->size(), jacobian);
template <typename Residuals>
bool NumericJacobian(const Residuals& residuals, const Eigen::VectorXd& x,
                     const Eigen::VectorXd& typical_scale, Eigen::Index residual_count,
                     Eigen::MatrixXd* jacobian) {
  const double root = std::cbrt(std::numeric_limits<double>::epsilon());
  jacobian->resize(residual_count, x.size());
  Eigen::VectorXd plus, minus;
  Eigen::VectorXd xs = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = root * std::max(std::abs(x[i]), typical_scale[i]);
    const double up = x[i] + h, down = x[i] - h;  // divide by the representable difference
    xs[i] = up;
    if (!residuals(xs, &plus) || plus.size() != residual_count) return false;
    xs[i] = down;
    if (!residuals(xs, &minus) || minus.size() != residual_count) return false;
    xs[i] = x[i];
    jacobian->col(i) = (plus - minus) / (up - down);
  }
  return true;
}

// A deterministic orthonormal basis (b1, b2) of the plane perpendicular to the unit n, with
// b1 × b2 = n: Duff et al. 2017, "Building an orthonormal basis, revisited". A fixed function of
// n, smooth except across n_z = 0, so the shapes' parameterisations built on it are too.
inline void PerpendicularBasis(const Eigen::Vector3d& n, Eigen::Vector3d* b1, Eigen::Vector3d* b2) {
  const double sign = std::copysign(1.0, n.z());
  const double a = -1.0 / (sign + n.z());
  const double b = n.x() * n.y() * a;
  *b1 = Eigen::Vector3d(1.0 + sign * n.x() * n.x() * a, sign * b, -sign * n.x());
  *b2 = Eigen::Vector3d(b, sign + n.y() * n.y() * a, -n.y());
}

// The diagonal of the points' bounding box: the support's extent, against which the refits judge
// a radius implausible (a radius beyond ~1e6 extents means the solve ran off towards a plane).
inline double Extent(std::span<const Eigen::Vector3d> points) {
  if (points.empty()) return 0.0;
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

// Shared by every shape with a radius: finite, positive and below kMaxRadiusPerExtent times the
// extent of the points it was fitted to.
inline constexpr double kMaxRadiusPerExtent = 1e6;
inline bool PlausibleRadius(double radius, double extent) {
  return std::isfinite(radius) && radius > 0.0 && radius <= kMaxRadiusPerExtent * extent;
}

}  // namespace primesh::detect::internal

#endif  // PRIMESH_SRC_DETECT_LEAST_SQUARES_H_
