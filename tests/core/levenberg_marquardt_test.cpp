#include "core/levenberg_marquardt.h"

#include <gtest/gtest.h>

#include <cmath>

namespace ph {
namespace {

// Rosenbrock as least squares: r = (10 (y - x^2), 1 - x), minimum 0 at (1, 1).
Eigen::VectorXd rosenbrock(const Eigen::VectorXd& p) {
  return Eigen::Vector2d(10 * (p[1] - p[0] * p[0]), 1 - p[0]);
}
Eigen::MatrixXd rosenbrockJacobian(const Eigen::VectorXd& p, const Eigen::VectorXd&) {
  Eigen::MatrixXd J(2, 2);
  J << -20 * p[0], 10, -1, 0;
  return J;
}

TEST(LevenbergMarquardt, RecoversTheRosenbrockMinimumWithMonotoneCost) {
  Eigen::VectorXd x = Eigen::Vector2d(-1.2, 1.0);
  LevenbergMarquardtOptions o;
  o.max_iterations = 200;
  o.relative_tolerance = 0;
  const LevenbergMarquardtReport rep = levenbergMarquardt(rosenbrock, rosenbrockJacobian, x, o);
  EXPECT_NEAR(x[0], 1.0, 1e-6);
  EXPECT_NEAR(x[1], 1.0, 1e-6);
  EXPECT_LT(rep.final_cost, 1e-12);
  ASSERT_FALSE(rep.costs.empty());
  EXPECT_EQ(int(rep.costs.size()), rep.iterations);
  double prev = rep.initial_cost;
  for (double c : rep.costs) {
    EXPECT_LT(c, prev);  // every accepted step lowers the cost
    prev = c;
  }
  EXPECT_DOUBLE_EQ(rep.final_cost, rosenbrock(x).squaredNorm());
}

TEST(LevenbergMarquardt, NumericJacobianRecoversKnownCurveParameters) {
  // y = a exp(b t) + c sampled exactly; the fit must return (a, b, c).
  const double a = 2.5, b = -1.3, c = 0.4;
  Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(30, 0.0, 3.0), y(30);
  for (int i = 0; i < 30; ++i) y[i] = a * std::exp(b * t[i]) + c;
  auto residual = [&](const Eigen::VectorXd& p) {
    Eigen::VectorXd r(30);
    for (int i = 0; i < 30; ++i) r[i] = p[0] * std::exp(p[1] * t[i]) + p[2] - y[i];
    return r;
  };
  auto jacobian = [&](const Eigen::VectorXd& p, const Eigen::VectorXd& r) {
    return centralDifferenceJacobian(residual, p, r.size());
  };
  Eigen::VectorXd x = Eigen::Vector3d(1, -0.5, 0);
  LevenbergMarquardtOptions o;
  o.max_iterations = 100;
  o.relative_tolerance = 1e-14;
  levenbergMarquardt(residual, jacobian, x, o);
  EXPECT_NEAR(x[0], a, 1e-5);
  EXPECT_NEAR(x[1], b, 1e-5);
  EXPECT_NEAR(x[2], c, 1e-5);
}

TEST(LevenbergMarquardt, ProjectionKeepsTheSolutionFeasible) {
  // Minimum of (x - 2)^2 under x <= 1 is the bound.
  auto residual = [](const Eigen::VectorXd& p) { return Eigen::VectorXd::Constant(1, p[0] - 2); };
  auto jacobian = [](const Eigen::VectorXd&, const Eigen::VectorXd&) {
    return Eigen::MatrixXd::Constant(1, 1, 1.0);
  };
  auto clamp = [](Eigen::VectorXd& p) { p[0] = std::min(p[0], 1.0); };
  Eigen::VectorXd x = Eigen::VectorXd::Constant(1, -3.0);
  levenbergMarquardt(residual, jacobian, clamp, x, LevenbergMarquardtOptions{});
  EXPECT_DOUBLE_EQ(x[0], 1.0);
}

TEST(LevenbergMarquardt, StopsAtTheIterationBudgetAndOnConvergence) {
  Eigen::VectorXd x = Eigen::Vector2d(-1.2, 1.0);
  LevenbergMarquardtOptions o;
  o.max_iterations = 3;
  o.relative_tolerance = 0;
  const auto rep = levenbergMarquardt(rosenbrock, rosenbrockJacobian, x, o);
  EXPECT_EQ(rep.iterations, 3);
  EXPECT_FALSE(rep.converged);
  // A linear problem converges in one step; the next gains nothing and stops the solver.
  auto residual = [](const Eigen::VectorXd& p) { return Eigen::Vector2d(p[0] - 1, 2 * p[0] - 2); };
  auto jacobian = [](const Eigen::VectorXd&, const Eigen::VectorXd&) {
    return Eigen::MatrixXd(Eigen::Vector2d(1, 2));
  };
  Eigen::VectorXd z = Eigen::VectorXd::Constant(1, 5.0);
  const auto lin = levenbergMarquardt(residual, jacobian, z, LevenbergMarquardtOptions{});
  EXPECT_NEAR(z[0], 1.0, 1e-9);
  EXPECT_LT(lin.iterations, 50);
}

TEST(LevenbergMarquardtOptions, DefaultsAreValidAndBadValuesAreRejected) {
  EXPECT_TRUE(LevenbergMarquardtOptions{}.check().ok());
  auto rejects = [](auto mutate) {
    LevenbergMarquardtOptions o;
    mutate(o);
    return o.check().code() == ErrorCode::kInvalidArgument;
  };
  EXPECT_TRUE(rejects([](auto& o) { o.max_iterations = -1; }));
  EXPECT_TRUE(rejects([](auto& o) { o.max_tries = 0; }));
  EXPECT_TRUE(rejects([](auto& o) { o.initial_lambda = 0; }));
  EXPECT_TRUE(rejects([](auto& o) { o.lambda_decrease = 0.5; }));
  EXPECT_TRUE(rejects([](auto& o) { o.lambda_increase = 1; }));
  EXPECT_TRUE(rejects([](auto& o) { o.min_lambda = 0; }));
  EXPECT_TRUE(rejects([](auto& o) { o.diagonal_epsilon = -1; }));
  EXPECT_TRUE(rejects([](auto& o) { o.relative_tolerance = NAN; }));
}

}  // namespace
}  // namespace ph
