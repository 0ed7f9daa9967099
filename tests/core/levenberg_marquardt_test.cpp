#include "core/base/levenberg_marquardt.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {

// Rosenbrock's valley as least squares: r = (10 (y - x^2), 1 - x), minimum 0 at (1, 1).
void Rosenbrock(const Eigen::VectorXd& t, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
  *r = Eigen::Vector2d(10.0 * (t[1] - t[0] * t[0]), 1.0 - t[0]);
  if (j) {
    j->resize(2, 2);
    *j << -20.0 * t[0], 10.0, -1.0, 0.0;
  }
}

// y = a exp(b x) sampled with a fixed, deterministic "noise" pattern: a nonzero minimum.
Eigen::VectorXd ExponentialResiduals(const Eigen::VectorXd& t) {
  Eigen::VectorXd r(20);
  for (int i = 0; i < 20; ++i) {
    const double x = 0.1 * i;
    const double y = 2.0 * std::exp(-1.3 * x) + 0.01 * std::sin(7.0 * i);
    r[i] = t[0] * std::exp(t[1] * x) - y;
  }
  return r;
}

TEST(LevenbergMarquardt, ConvergesOnRosenbrockAndSaysWhy) {
  const LevenbergMarquardtResult result = SolveLevenbergMarquardt(Rosenbrock, Eigen::Vector2d(-1.2, 1.0));
  EXPECT_TRUE(result.converged);
  EXPECT_NE(result.stop, LevenbergMarquardtStop::kMaxIterations);
  EXPECT_NE(result.stop, LevenbergMarquardtStop::kNoDescent);
  // A zero-residual problem: the solution to rounding (1e-8 covers the cost tolerance of 1e-12
  // relative, i.e. a parameter error of about sqrt(1e-12) of the start's residual scale at worst).
  EXPECT_NEAR(result.parameters[0], 1.0, 1e-6);
  EXPECT_NEAR(result.parameters[1], 1.0, 1e-6);
  EXPECT_LT(result.cost, 1e-12);
}

TEST(LevenbergMarquardt, ReportsNotConvergedWhenTheBudgetRunsOut) {
  LevenbergMarquardtConfig config;
  config.max_iterations = 2;  // Rosenbrock from (-1.2, 1) needs far more than two steps
  const LevenbergMarquardtResult result = SolveLevenbergMarquardt(Rosenbrock, Eigen::Vector2d(-1.2, 1.0), config);
  EXPECT_FALSE(result.converged);
  EXPECT_EQ(result.stop, LevenbergMarquardtStop::kMaxIterations);
  EXPECT_EQ(result.iterations, 2);
  EXPECT_GT(result.cost, 1e-6);
}

TEST(LevenbergMarquardt, AnalyticAndNumericalJacobiansReachTheSameMinimum) {
  const ResidualFunction numeric = ExponentialResiduals;
  const ResidualJacobianFunction analytic = [](const Eigen::VectorXd& t, Eigen::VectorXd* r, Eigen::MatrixXd* j) {
    *r = ExponentialResiduals(t);
    if (j) {
      j->resize(20, 2);
      for (int i = 0; i < 20; ++i) {
        const double x = 0.1 * i, e = std::exp(t[1] * x);
        (*j)(i, 0) = e;
        (*j)(i, 1) = t[0] * x * e;
      }
    }
  };
  const Eigen::Vector2d start(1.0, 0.0);
  const LevenbergMarquardtResult a = SolveLevenbergMarquardt(analytic, start);
  const LevenbergMarquardtResult n = SolveLevenbergMarquardt(numeric, start);
  ASSERT_TRUE(a.converged);
  ASSERT_TRUE(n.converged);
  // Same minimum: central differences are accurate to ~1e-10 here, the minimum is well conditioned.
  EXPECT_LT((a.parameters - n.parameters).norm(), 1e-7);
  EXPECT_NEAR(a.parameters[0], 2.0, 0.02);  // the sine pattern shifts the fit by ~1% of a
  EXPECT_NEAR(a.parameters[1], -1.3, 0.02);
  EXPECT_LT((a.jacobian - n.jacobian).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_GT(a.cost, 0.0);  // a nonzero minimum: converged by tolerance, not by a zero cost
}

TEST(LevenbergMarquardt, AlreadyAtTheMinimumStopsAtOnce) {
  const LevenbergMarquardtResult result = SolveLevenbergMarquardt(Rosenbrock, Eigen::Vector2d(1.0, 1.0));
  EXPECT_TRUE(result.converged);
  EXPECT_EQ(result.stop, LevenbergMarquardtStop::kGradientTolerance);
  EXPECT_EQ(result.iterations, 1);
}

TEST(LevenbergMarquardt, ValidateNamesTheFieldAndValue) {
  LevenbergMarquardtConfig config;
  config.max_iterations = 0;
  try {
    config.Validate();
    ADD_FAILURE() << "accepted max_iterations = 0";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("max_iterations = 0"), std::string::npos) << e.what();
  }
  config = {};
  config.initial_lambda = -1.0;
  EXPECT_THROW(config.Validate(), InputError);
  config = {};
  config.relative_tolerance = std::nan("");
  EXPECT_THROW(config.Validate(), InputError);
  EXPECT_NO_THROW(LevenbergMarquardtConfig{}.Validate());
}

}  // namespace
}  // namespace navcal::core
