// The internal solver shared by the shapes' refits (lib/src/detect/least_squares.h): convergence
// on a curved valley, refused steps, the conditioning report, the numeric Jacobian and the
// perpendicular basis.
#include "lib/src/detect/least_squares.h"

#include <cmath>
#include <vector>

#include "gtest/gtest.h"
#include "primesh/core/random.h"

namespace primesh::detect::internal {
namespace {

// Rosenbrock's valley as least squares: r = (10·(y − x²), 1 − x), minimum 0 at (1, 1).
struct Rosenbrock {
  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    r->resize(2);
    *r << 10.0 * (x[1] - x[0] * x[0]), 1.0 - x[0];
    if (jacobian) {
      jacobian->resize(2, 2);
      *jacobian << -20.0 * x[0], 10.0, -1.0, 0.0;
    }
    return true;
  }
};

TEST(LeastSquaresTest, ConvergesOnRosenbrocksValley) {
  Eigen::VectorXd x0(2);
  x0 << -1.2, 1.0;
  const LeastSquaresResult fit = MinimizeLeastSquares(Rosenbrock{}, x0);
  EXPECT_TRUE(fit.converged);
  EXPECT_NEAR(fit.x[0], 1.0, 1e-10);
  EXPECT_NEAR(fit.x[1], 1.0, 1e-10);
  EXPECT_LT(fit.final_cost, 1e-20);
  EXPECT_GT(fit.initial_cost, 1.0);
  EXPECT_GT(fit.iterations, 1);
  EXPECT_GT(fit.reciprocal_condition, 1e-4);
}

// Exponential decay a·exp(−b·t) through noisy data, with b > 0 enforced by refusing steps.
struct Decay {
  std::vector<double> t, y;
  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    if (!(x[1] > 0.0)) return false;
    const auto m = static_cast<Eigen::Index>(t.size());
    r->resize(m);
    if (jacobian) jacobian->resize(m, 2);
    for (Eigen::Index i = 0; i < m; ++i) {
      const double e = std::exp(-x[1] * t[i]);
      (*r)[i] = x[0] * e - y[i];
      if (jacobian) jacobian->row(i) << e, -x[0] * t[i] * e;
    }
    return true;
  }
};

TEST(LeastSquaresTest, RefusedStepsAreRetriedWithMoreDamping) {
  Decay problem;
  RandomStream rng(1, "least_squares_test.decay");
  for (int i = 0; i < 50; ++i) {
    problem.t.push_back(0.1 * i);
    problem.y.push_back(3.0 * std::exp(-0.7 * 0.1 * i) + 1e-3 * rng.Normal());
  }
  Eigen::VectorXd x0(2);
  x0 << 1.0, 1e-3;  // the undamped first step would make b negative
  const LeastSquaresResult fit = MinimizeLeastSquares(problem, x0);
  EXPECT_TRUE(fit.converged);
  EXPECT_NEAR(fit.x[0], 3.0, 1e-2);
  EXPECT_NEAR(fit.x[1], 0.7, 1e-2);
  // A start the problem refuses: no solve.
  x0[1] = -1.0;
  EXPECT_FALSE(MinimizeLeastSquares(problem, x0).converged);
}

// Two parameters that only enter as their sum: singular JᵀJ.
struct SumOnly {
  bool Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* r, Eigen::MatrixXd* jacobian) const {
    r->resize(3);
    *r << x[0] + x[1] - 1.0, 2.0 * (x[0] + x[1]) - 2.5, x[2] - 4.0;
    if (jacobian) {
      jacobian->resize(3, 3);
      *jacobian << 1, 1, 0, 2, 2, 0, 0, 0, 1;
    }
    return true;
  }
};

TEST(LeastSquaresTest, ReportsARankDeficientProblem) {
  const LeastSquaresResult fit = MinimizeLeastSquares(SumOnly{}, Eigen::VectorXd::Ones(3));
  EXPECT_LT(fit.reciprocal_condition, kMinReciprocalCondition);
  EXPECT_NEAR(fit.x[2], 4.0, 1e-9);
}

TEST(LeastSquaresTest, NumericJacobianMatchesTheAnalyticOne) {
  Decay problem;
  for (int i = 0; i < 20; ++i) {
    problem.t.push_back(0.2 * i);
    problem.y.push_back(0.0);
  }
  Eigen::VectorXd x(2), scale(2);
  x << 2.0, 0.3;
  scale << 1.0, 1.0;
  Eigen::VectorXd r;
  Eigen::MatrixXd analytic, numeric;
  ASSERT_TRUE(problem.Evaluate(x, &r, &analytic));
  auto residuals = [&](const Eigen::VectorXd& y, Eigen::VectorXd* out) {
    return problem.Evaluate(y, out, nullptr);
  };
  ASSERT_TRUE(NumericJacobian(residuals, x, scale, r.size(), &numeric));
  EXPECT_LT((numeric - analytic).cwiseAbs().maxCoeff(), 1e-8);
}

TEST(LeastSquaresTest, PerpendicularBasisIsRightHandedAndOrthonormal) {
  RandomStream rng(2, "least_squares_test.basis");
  std::vector<Eigen::Vector3d> normals = {Eigen::Vector3d::UnitZ(), -Eigen::Vector3d::UnitZ(),
                                          Eigen::Vector3d::UnitX(), -Eigen::Vector3d::UnitY(),
                                          Eigen::Vector3d(1, 1, -1e-300).normalized()};
  for (int i = 0; i < 100; ++i) {
    normals.push_back(Eigen::Vector3d(rng.Normal(), rng.Normal(), rng.Normal()).normalized());
  }
  for (const Eigen::Vector3d& n : normals) {
    Eigen::Vector3d b1, b2;
    PerpendicularBasis(n, &b1, &b2);
    EXPECT_NEAR(b1.norm(), 1.0, 1e-14);
    EXPECT_NEAR(b2.norm(), 1.0, 1e-14);
    EXPECT_NEAR(b1.dot(n), 0.0, 1e-14);
    EXPECT_NEAR(b2.dot(n), 0.0, 1e-14);
    EXPECT_NEAR((b1.cross(b2) - n).norm(), 0.0, 1e-14);
  }
}

TEST(LeastSquaresTest, PlausibleRadius) {
  EXPECT_TRUE(PlausibleRadius(1.0, 1.0));
  EXPECT_TRUE(PlausibleRadius(1e6, 1.0));
  EXPECT_FALSE(PlausibleRadius(2e6, 1.0));
  EXPECT_FALSE(PlausibleRadius(0.0, 1.0));
  EXPECT_FALSE(PlausibleRadius(-1.0, 1.0));
  EXPECT_FALSE(PlausibleRadius(NAN, 1.0));
  EXPECT_FALSE(PlausibleRadius(1.0, 0.0));
  std::vector<Eigen::Vector3d> points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(3, 4, 0)};
  EXPECT_DOUBLE_EQ(Extent(points), 5.0);
}

}  // namespace
}  // namespace primesh::detect::internal
