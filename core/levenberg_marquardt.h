#pragma once
// A small dense Levenberg-Marquardt solver for least-squares problems of a few dozen parameters:
// minimises |r(x)|^2 given callbacks for the residual vector r(x) and its Jacobian.
//
// Each iteration solves (J^T J + lambda diag(J^T J) + epsilon I) delta = -J^T r (Marquardt's
// scaling, so the damping is invariant to the parameters' units), retrying with a larger
// lambda until the cost decreases. Stopping rule: the solver returns after `max_iterations`
// accepted steps, when `max_tries` damping increases in one iteration all fail to lower the cost,
// or when an accepted step lowers the cost by less than `relative_tolerance` of it. The cost
// therefore never increases, and `x` is always the best point seen.

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/error.h"

namespace ph {

struct LevenbergMarquardtOptions {
  int max_iterations = 50;            // accepted-step budget, >= 0
  int max_tries = 10;                 // damping increases per iteration before giving up, >= 1
  double initial_lambda = 1e-3;       // damping of the first step, relative to diag(J^T J), > 0
  double lambda_decrease = 3;         // lambda /= this after an accepted step, >= 1
  double lambda_increase = 4;         // lambda *= this after a rejected step, > 1
  double min_lambda = 1e-9;           // lambda never drops below this, > 0
  double diagonal_epsilon = 1e-12;    // added to the damped diagonal against singular J^T J, >= 0
  double relative_tolerance = 1e-10;  // converged when a step gains less than this share, >= 0

  Status check() const {
    auto bad = [](const std::string& what) {
      return makeError(ErrorCode::kInvalidArgument, "LevenbergMarquardtOptions." + what);
    };
    if (max_iterations < 0) return bad("max_iterations must be >= 0");
    if (max_tries < 1) return bad("max_tries must be >= 1");
    if (!(initial_lambda > 0 && std::isfinite(initial_lambda)))
      return bad("initial_lambda must be > 0");
    if (!(lambda_decrease >= 1 && std::isfinite(lambda_decrease)))
      return bad("lambda_decrease must be >= 1");
    if (!(lambda_increase > 1 && std::isfinite(lambda_increase)))
      return bad("lambda_increase must be > 1");
    if (!(min_lambda > 0 && std::isfinite(min_lambda))) return bad("min_lambda must be > 0");
    if (!(diagonal_epsilon >= 0 && std::isfinite(diagonal_epsilon)))
      return bad("diagonal_epsilon must be >= 0");
    if (!(relative_tolerance >= 0 && std::isfinite(relative_tolerance)))
      return bad("relative_tolerance must be >= 0");
    return Status::success();
  }
};

struct LevenbergMarquardtReport {
  int iterations = 0;         // accepted steps
  bool converged = false;     // stopped by relative_tolerance (not by the budget or stalling)
  double initial_cost = 0;    // |r|^2 at the start
  double final_cost = 0;      // |r|^2 at the returned x
  std::vector<double> costs;  // |r|^2 after each accepted step
};

// Central-difference Jacobian of `residual` at x, with step relative_step * max(1, |x_k|) per
// parameter; `rows` is the residual vector's length.
template <typename ResidualFn>
Eigen::MatrixXd centralDifferenceJacobian(const ResidualFn& residual, const Eigen::VectorXd& x,
                                          Eigen::Index rows, double relative_step = 1e-5) {
  Eigen::MatrixXd J(rows, x.size());
  for (Eigen::Index c = 0; c < x.size(); ++c) {
    const double h = relative_step * std::max(1.0, std::abs(x[c]));
    Eigen::VectorXd a = x, b = x;
    a[c] += h;
    b[c] -= h;
    J.col(c) = (residual(a) - residual(b)) / (2 * h);
  }
  return J;
}

// Minimises |residual(x)|^2 from the given x, in place. `jacobian(x, r)` returns d r / d x at x
// (r = residual(x)); `project(x)` maps a trial point onto the feasible set (e.g. clamps bounds)
// before it is evaluated. The options must pass check().
template <typename ResidualFn, typename JacobianFn, typename ProjectFn>
LevenbergMarquardtReport levenbergMarquardt(const ResidualFn& residual, const JacobianFn& jacobian,
                                            const ProjectFn& project, Eigen::VectorXd& x,
                                            const LevenbergMarquardtOptions& options) {
  assert(options.check().ok());
  LevenbergMarquardtReport report;
  Eigen::VectorXd r = residual(x);
  double cost = r.squaredNorm();
  report.initial_cost = report.final_cost = cost;
  double lambda = options.initial_lambda;
  const Eigen::Index n = x.size();
  for (int it = 0; it < options.max_iterations; ++it) {
    const Eigen::MatrixXd J = jacobian(x, r);
    const Eigen::MatrixXd A = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    bool improved = false;
    for (int tries = 0; tries < options.max_tries && !improved; ++tries) {
      Eigen::MatrixXd Ad = A;
      for (Eigen::Index c = 0; c < n; ++c) Ad(c, c) += lambda * A(c, c) + options.diagonal_epsilon;
      const Eigen::VectorXd delta = Ad.ldlt().solve(-g);
      Eigen::VectorXd q = x + delta;
      project(q);
      Eigen::VectorXd rq = residual(q);
      const double cq = rq.squaredNorm();
      if (cq < cost) {
        improved = true;
        const double rel = (cost - cq) / std::max(cost, 1e-30);
        x = std::move(q);
        r = std::move(rq);
        cost = cq;
        report.final_cost = cost;
        report.costs.push_back(cost);
        ++report.iterations;
        lambda = std::max(options.min_lambda, lambda / options.lambda_decrease);
        if (rel < options.relative_tolerance) {
          report.converged = true;
          return report;
        }
      } else {
        lambda *= options.lambda_increase;
      }
    }
    if (!improved) return report;
  }
  return report;
}

// Without a feasible-set projection.
template <typename ResidualFn, typename JacobianFn>
LevenbergMarquardtReport levenbergMarquardt(const ResidualFn& residual, const JacobianFn& jacobian,
                                            Eigen::VectorXd& x,
                                            const LevenbergMarquardtOptions& options) {
  return levenbergMarquardt(
      residual, jacobian, [](Eigen::VectorXd&) {}, x, options);
}

}  // namespace ph
