#include "core/base/levenberg_marquardt.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {

constexpr int kDampingAttempts = 30;  // lambda grows 10x per attempt: 1e30 times the start at most
// When no damping lowers the cost any more, the cost is at its minimum to rounding if the residual
// is also orthogonal to the Jacobian's columns to this cosine.
constexpr double kNoDescentCosine = 1e-6;

// MINPACK's orthogonality measure: max_j |J_j^T r| / (|J_j| |r|), 0 at a stationary point.
double GradientCosine(const Eigen::MatrixXd& jacobian, const Eigen::VectorXd& residuals) {
  const double r = residuals.norm();
  if (r == 0.0) return 0.0;
  const Eigen::VectorXd g = jacobian.transpose() * residuals;
  double worst = 0.0;
  for (Eigen::Index j = 0; j < g.size(); ++j) {
    const double c = jacobian.col(j).norm();
    if (c > 0.0) worst = std::max(worst, std::abs(g[j]) / (c * r));
  }
  return worst;
}

void RequirePositive(double value, const char* field) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    std::ostringstream message;
    message << "LevenbergMarquardtConfig." << field << " = " << value << ": must be a positive finite number";
    throw InputError(message.str());
  }
}

}  // namespace

void LevenbergMarquardtConfig::Validate() const {
  if (max_iterations < 1) {
    throw InputError("LevenbergMarquardtConfig.max_iterations = " + std::to_string(max_iterations) +
                     ": must be at least 1");
  }
  RequirePositive(initial_lambda, "initial_lambda");
  RequirePositive(relative_tolerance, "relative_tolerance");
  RequirePositive(step_tolerance, "step_tolerance");
  RequirePositive(gradient_tolerance, "gradient_tolerance");
  RequirePositive(jacobian_step, "jacobian_step");
}

Eigen::MatrixXd NumericalJacobian(const ResidualFunction& f, const Eigen::VectorXd& theta, double relative_step) {
  const Eigen::VectorXd f0 = f(theta);
  Eigen::MatrixXd jacobian(f0.size(), theta.size());
  Eigen::VectorXd probe = theta;
  for (Eigen::Index i = 0; i < theta.size(); ++i) {
    const double h = relative_step * std::max(std::abs(theta[i]), 1.0);
    probe[i] = theta[i] + h;
    const Eigen::VectorXd plus = f(probe);
    probe[i] = theta[i] - h;
    const Eigen::VectorXd minus = f(probe);
    probe[i] = theta[i];
    jacobian.col(i) = (plus - minus) / (2.0 * h);
  }
  return jacobian;
}

// Marquardt's method: solve (J^T J + lambda diag(J^T J)) delta = -J^T r; accept a step that lowers
// the cost and shrink lambda, otherwise grow lambda and try again. Converged only by a tolerance
// (cost, step or gradient); running out of iterations or of damping is reported as it is.
LevenbergMarquardtResult SolveLevenbergMarquardt(const ResidualJacobianFunction& f, const Eigen::VectorXd& initial,
                                                 const LevenbergMarquardtConfig& config) {
  config.Validate();
  LevenbergMarquardtResult result;
  result.parameters = initial;
  f(initial, &result.residuals, &result.jacobian);
  result.cost = result.residuals.squaredNorm();
  double lambda = config.initial_lambda;
  Eigen::VectorXd residuals;
  result.stop = LevenbergMarquardtStop::kMaxIterations;
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    result.iterations = iteration + 1;
    const Eigen::MatrixXd jtj = result.jacobian.transpose() * result.jacobian;
    const Eigen::VectorXd gradient = result.jacobian.transpose() * result.residuals;
    if (GradientCosine(result.jacobian, result.residuals) <= config.gradient_tolerance) {
      result.stop = LevenbergMarquardtStop::kGradientTolerance;
      break;
    }
    const Eigen::VectorXd diagonal = jtj.diagonal().cwiseMax(1e-12 * std::max(jtj.diagonal().maxCoeff(), 1e-300));
    bool improved = false;
    bool stopped = false;
    for (int attempt = 0; attempt < kDampingAttempts && !improved; ++attempt) {
      Eigen::MatrixXd damped = jtj;
      damped.diagonal() += lambda * diagonal;
      const Eigen::VectorXd delta = damped.ldlt().solve(-gradient);
      const Eigen::VectorXd candidate = result.parameters + delta;
      f(candidate, &residuals, nullptr);
      const double cost = residuals.squaredNorm();
      if (std::isfinite(cost) && cost < result.cost) {
        const double drop = (result.cost - cost) / result.cost;
        const bool small_step =
            delta.norm() < config.step_tolerance * (result.parameters.norm() + config.step_tolerance);
        result.parameters = candidate;
        result.residuals = residuals;
        result.cost = cost;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (drop < config.relative_tolerance) {
          result.stop = LevenbergMarquardtStop::kCostTolerance;
          stopped = true;
        } else if (small_step) {
          result.stop = LevenbergMarquardtStop::kStepTolerance;
          stopped = true;
        }
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved) {
      result.stop = LevenbergMarquardtStop::kNoDescent;
      break;
    }
    f(result.parameters, &result.residuals, &result.jacobian);
    if (stopped) break;
  }
  result.gradient_cosine = GradientCosine(result.jacobian, result.residuals);
  if (result.stop == LevenbergMarquardtStop::kNoDescent && result.gradient_cosine <= kNoDescentCosine) {
    result.stop = LevenbergMarquardtStop::kGradientTolerance;
  }
  result.converged = result.stop == LevenbergMarquardtStop::kCostTolerance ||
                     result.stop == LevenbergMarquardtStop::kStepTolerance ||
                     result.stop == LevenbergMarquardtStop::kGradientTolerance;
  return result;
}

LevenbergMarquardtResult SolveLevenbergMarquardt(const ResidualFunction& f, const Eigen::VectorXd& initial,
                                                 const LevenbergMarquardtConfig& config) {
  const ResidualJacobianFunction with_jacobian = [&](const Eigen::VectorXd& theta, Eigen::VectorXd* r,
                                                     Eigen::MatrixXd* j) {
    *r = f(theta);
    if (j) *j = NumericalJacobian(f, theta, config.jacobian_step);
  };
  return SolveLevenbergMarquardt(with_jacobian, initial, config);
}

}  // namespace navcal::core
