#include "core/calibration/floor_model_draws.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "core/calibration/floor_polynomial.hpp"

namespace navcal::core {

FloorModelErrorDraws::FloorModelErrorDraws(const FloorModel& model, const std::vector<Eigen::Vector2d>& pixels) {
  const Eigen::MatrixXd& c = model.unscaled_covariance;
  if (c.size() == 0 || c.rows() != c.cols() || !c.allFinite() || !(model.sigma_m > 0.0)) return;
  // The full parameter vector: the polynomial's x then y coefficients (covariance C for each,
  // independent), or the radial model's parameters (covariance C).
  const bool polynomial = model.kind == FloorModelKind::kPolynomial;
  const Eigen::Index n = c.rows();
  Eigen::MatrixXd full = Eigen::MatrixXd::Zero(polynomial ? 2 * n : n, polynomial ? 2 * n : n);
  if (polynomial) {
    full.topLeftCorner(n, n) = c;
    full.bottomRightCorner(n, n) = c;
  } else {
    full = c;
  }
  // A factor of the (positive semi-definite) covariance by its eigen-decomposition: robust where
  // Cholesky fails on a rank-deficient C.
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (full + full.transpose()));
  if (eigen.info() != Eigen::Success) return;
  factor_ = model.sigma_m * eigen.eigenvectors() * eigen.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  for (const auto& pixel : pixels) {
    Eigen::Matrix<double, 2, Eigen::Dynamic> j(2, full.rows());
    if (polynomial) {
      const Eigen::VectorXd t = PolynomialTerms(model.polynomial.normalization.Apply(pixel), model.polynomial.order);
      if (t.size() != n) return;
      j.setZero();
      j.block(0, 0, 1, n) = t.transpose();
      j.block(1, n, 1, n) = t.transpose();
    } else {
      model.radial.Map(pixel, &j);
      if (j.cols() != n) return;
    }
    jacobians_.push_back(j);
  }
  valid_ = factor_.allFinite();
}

std::vector<Eigen::Vector2d> FloorModelErrorDraws::Draw(std::mt19937_64& rng) const {
  // Box-Muller on the engine's bits (std::normal_distribution differs between libraries; the
  // engine does not): the same seed gives the same draws everywhere.
  const auto uniform = [&rng] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  Eigen::VectorXd z(factor_.cols());
  for (Eigen::Index i = 0; i < z.size(); i += 2) {
    const double r = std::sqrt(-2.0 * std::log(uniform())), a = 2.0 * 3.14159265358979323846 * uniform();
    z[i] = r * std::cos(a);
    if (i + 1 < z.size()) z[i + 1] = r * std::sin(a);
  }
  const Eigen::VectorXd delta = factor_ * z;
  std::vector<Eigen::Vector2d> out;
  out.reserve(jacobians_.size());
  for (const auto& j : jacobians_) out.push_back(j * delta);
  return out;
}

}  // namespace navcal::core
