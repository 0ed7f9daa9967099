#include "core/base/levenberg_marquardt.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>

namespace navcal::core {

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
// the cost and shrink lambda, otherwise grow lambda and try again.
LevenbergMarquardtResult SolveLevenbergMarquardt(const ResidualFunction& f, const Eigen::VectorXd& initial,
                                                 const LevenbergMarquardtConfig& config) {
  LevenbergMarquardtResult result;
  result.parameters = initial;
  result.residuals = f(initial);
  result.cost = result.residuals.squaredNorm();
  double lambda = config.initial_lambda;
  for (int iteration = 0; iteration < config.max_iterations; ++iteration) {
    result.iterations = iteration + 1;
    const Eigen::MatrixXd jacobian = NumericalJacobian(f, result.parameters, config.jacobian_step);
    const Eigen::MatrixXd jtj = jacobian.transpose() * jacobian;
    const Eigen::VectorXd gradient = jacobian.transpose() * result.residuals;
    const Eigen::VectorXd diagonal = jtj.diagonal().cwiseMax(1e-12);
    bool improved = false;
    for (int attempt = 0; attempt < 30 && !improved; ++attempt) {
      Eigen::MatrixXd damped = jtj;
      damped.diagonal() += lambda * diagonal;
      const Eigen::VectorXd delta = damped.ldlt().solve(-gradient);
      const Eigen::VectorXd candidate = result.parameters + delta;
      const Eigen::VectorXd residuals = f(candidate);
      const double cost = residuals.squaredNorm();
      if (std::isfinite(cost) && cost < result.cost) {
        const double drop = (result.cost - cost) / std::max(result.cost, 1e-300);
        result.parameters = candidate;
        result.residuals = residuals;
        result.cost = cost;
        lambda = std::max(lambda / 10.0, 1e-12);
        improved = true;
        if (drop < config.relative_tolerance) {
          result.converged = true;
        }
      } else {
        lambda *= 10.0;
      }
    }
    if (!improved || result.converged || result.cost == 0.0) {
      // No step lowers the cost any more: a (local) minimum to working precision.
      result.converged = true;
      break;
    }
  }
  result.jacobian = NumericalJacobian(f, result.parameters, config.jacobian_step);
  return result;
}

}  // namespace navcal::core
