#pragma once

#include <functional>

#include <Eigen/Core>

namespace navcal::core {

/// Settings of the small dense Levenberg-Marquardt solver.
struct LevenbergMarquardtConfig {
  int max_iterations = 200;           ///< outer iterations
  double initial_lambda = 1e-3;       ///< damping, relative to the diagonal of J^T J
  double relative_tolerance = 1e-12;  ///< stop when the cost falls by less than this fraction
  double jacobian_step = 1e-6;        ///< central-difference step, relative to max(|theta_i|, 1)
};

/// Result of a least-squares solve: parameters, the Jacobian at the solution, the cost.
struct LevenbergMarquardtResult {
  Eigen::VectorXd parameters;
  Eigen::MatrixXd jacobian;  ///< d residuals / d parameters at the solution
  Eigen::VectorXd residuals;
  double cost = 0.0;  ///< sum of squared residuals
  int iterations = 0;
  bool converged = false;
};

/// Residual function: parameters -> residual vector (fixed length).
using ResidualFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

/// Minimises |f(theta)|^2 from `initial` by Levenberg-Marquardt with a numerical (central
/// difference) Jacobian and Marquardt's diagonal scaling. Dense; meant for tens of parameters.
LevenbergMarquardtResult SolveLevenbergMarquardt(const ResidualFunction& f, const Eigen::VectorXd& initial,
                                                 const LevenbergMarquardtConfig& config = {});

/// The central-difference Jacobian of f at theta.
Eigen::MatrixXd NumericalJacobian(const ResidualFunction& f, const Eigen::VectorXd& theta, double relative_step);

}  // namespace navcal::core
