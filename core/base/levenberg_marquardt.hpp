#pragma once

#include <functional>
#include <string>

#include <Eigen/Core>

namespace navcal::core {

/// Settings of the small dense Levenberg-Marquardt solver.
struct LevenbergMarquardtConfig {
  int max_iterations = 200;           ///< outer iterations (Jacobian evaluations), >= 1
  double initial_lambda = 1e-3;       ///< damping, relative to the diagonal of J^T J, > 0
  double relative_tolerance = 1e-12;  ///< converged when an accepted step lowers the cost by less than this fraction
  double step_tolerance = 1e-12;      ///< converged when |delta| < this * (|theta| + this)
  /// converged when the residual is orthogonal to every column of J to this cosine (MINPACK's gtol):
  /// max_j |J_j^T r| / (|J_j| |r|) <= gradient_tolerance
  double gradient_tolerance = 1e-10;
  double jacobian_step = 1e-6;  ///< central-difference step, relative to max(|theta_i|, 1)

  /// Throws InputError naming the field and its value when a setting is out of range.
  void Validate() const;
};

/// Why the solver stopped. Only the first three are convergence.
enum class LevenbergMarquardtStop {
  kCostTolerance,      ///< an accepted step lowered the cost by less than relative_tolerance
  kStepTolerance,      ///< the accepted step was negligible against the parameters
  kGradientTolerance,  ///< the gradient vanished (includes a zero cost)
  kMaxIterations,      ///< still improving when the iteration budget ran out: not converged
  kNoDescent,  ///< no damping found a lower cost though the residual is not orthogonal to J (cosine > 1e-6): not
               ///< converged
};

/// Result of a least-squares solve: parameters, the Jacobian at the solution, the cost.
struct LevenbergMarquardtResult {
  Eigen::VectorXd parameters;
  Eigen::MatrixXd jacobian;  ///< d residuals / d parameters at the solution
  Eigen::VectorXd residuals;
  double cost = 0.0;  ///< sum of squared residuals
  int iterations = 0;
  bool converged = false;        ///< true only for the three tolerance stops
  double gradient_cosine = 0.0;  ///< max_j |J_j^T r| / (|J_j| |r|) at the solution: 0 at an exact minimum
  LevenbergMarquardtStop stop = LevenbergMarquardtStop::kMaxIterations;
};

/// Residual function: parameters -> residual vector (fixed length).
using ResidualFunction = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;
/// Residuals and their Jacobian (rows: residuals, columns: parameters) at once.
using ResidualJacobianFunction = std::function<void(const Eigen::VectorXd&, Eigen::VectorXd*, Eigen::MatrixXd*)>;

/// Minimises |f(theta)|^2 from `initial` by Levenberg-Marquardt with Marquardt's diagonal scaling
/// and an analytic Jacobian (`f` fills the Jacobian when its pointer is not null). Dense; meant for
/// tens of parameters and thousands of residuals.
LevenbergMarquardtResult SolveLevenbergMarquardt(const ResidualJacobianFunction& f, const Eigen::VectorXd& initial,
                                                 const LevenbergMarquardtConfig& config = {});
/// The same with a numerical (central difference) Jacobian of `f`.
LevenbergMarquardtResult SolveLevenbergMarquardt(const ResidualFunction& f, const Eigen::VectorXd& initial,
                                                 const LevenbergMarquardtConfig& config = {});

/// The central-difference Jacobian of f at theta.
Eigen::MatrixXd NumericalJacobian(const ResidualFunction& f, const Eigen::VectorXd& theta, double relative_step);

}  // namespace navcal::core
