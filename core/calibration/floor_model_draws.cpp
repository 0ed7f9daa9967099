#include "core/calibration/floor_model_draws.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>

#include "core/calibration/floor_polynomial.hpp"

namespace navcal::core {
namespace {

// Standard normal deviates by Box-Muller on the engine's bits (std::normal_distribution differs
// between libraries; the engine does not): the same seed gives the same draws everywhere.
Eigen::VectorXd StandardNormals(std::mt19937_64& rng, Eigen::Index n) {
  const auto uniform = [&rng] { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; };
  Eigen::VectorXd z(n);
  for (Eigen::Index i = 0; i < n; i += 2) {
    const double r = std::sqrt(-2.0 * std::log(uniform())), a = 2.0 * 3.14159265358979323846 * uniform();
    z[i] = r * std::cos(a);
    if (i + 1 < n) z[i + 1] = r * std::sin(a);
  }
  return z;
}

// The refits' errors at the pixels: each refit's map minus the model's.
std::vector<std::vector<Eigen::Vector2d>> RefitErrors(const RadialFloorModel& model, const Eigen::MatrixXd& deltas,
                                                      const std::vector<Eigen::Vector2d>& pixels) {
  std::vector<Eigen::Vector2d> base;
  for (const auto& p : pixels) base.push_back(model.Map(p));
  const Eigen::VectorXd theta = model.Parameters();
  std::vector<std::vector<Eigen::Vector2d>> out;
  RadialFloorModel refit = model;
  for (Eigen::Index k = 0; k < deltas.rows(); ++k) {
    refit.SetParameters(theta + deltas.row(k).transpose());
    std::vector<Eigen::Vector2d> error;
    error.reserve(pixels.size());
    bool finite = true;
    for (std::size_t i = 0; i < pixels.size(); ++i) {
      error.push_back(refit.Map(pixels[i]) - base[i]);
      finite = finite && error.back().allFinite();
    }
    if (finite) out.push_back(std::move(error));  // a refit that maps a track pixel nowhere is no draw
  }
  return out;
}

}  // namespace

FloorModelErrorDraws::FloorModelErrorDraws(const FloorModel& model, const std::vector<Eigen::Vector2d>& pixels) {
  const bool polynomial = model.kind == FloorModelKind::kPolynomial;
  const Eigen::MatrixXd& r = model.refit_deltas;
  if (!polynomial && r.rows() >= 2 && r.cols() == model.radial.ParameterCount() && r.allFinite()) {
    refit_errors_ = RefitErrors(model.radial, r, pixels);
    if (refit_errors_.size() >= 2) {
      valid_ = true;
      return;
    }
    refit_errors_.clear();
  }
  const Eigen::MatrixXd& c = model.unscaled_covariance;
  if (c.size() == 0 || c.rows() != c.cols() || !c.allFinite() || !(model.sigma_m > 0.0)) return;
  // The full parameter vector: the polynomial's x then y coefficients (covariance C for each,
  // independent), or the radial model's parameters (covariance C).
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

std::vector<Eigen::Vector2d> FloorModelErrorDraws::Draw(std::size_t k, std::mt19937_64& rng) const {
  if (!refit_errors_.empty()) return refit_errors_[k % refit_errors_.size()];
  const Eigen::VectorXd delta = factor_ * StandardNormals(rng, factor_.cols());
  std::vector<Eigen::Vector2d> out;
  out.reserve(jacobians_.size());
  for (const auto& j : jacobians_) out.push_back(j * delta);
  return out;
}

Eigen::MatrixXd RadialRefitDeltas(const RadialFloorModel& model, double sigma_m,
                                  const std::vector<Eigen::Vector2d>& pixels, int count, std::uint64_t seed) {
  if (!(sigma_m > 0.0) || count < 2 || pixels.empty()) return {};
  std::vector<Eigen::Vector2d> predicted;
  for (const auto& p : pixels) predicted.push_back(model.Map(p));
  // The lens part alone, where the refits' Levenberg-Marquardt starts.
  RadialFloorModel lens = model;
  lens.correction_order = 0;
  lens.correction.resize(0, 2);
  const Eigen::VectorXd theta = model.Parameters();
  std::mt19937_64 rng(seed);
  std::vector<Eigen::VectorXd> rows;
  for (int k = 0; k < count; ++k) {
    const Eigen::VectorXd z = StandardNormals(rng, 2 * static_cast<Eigen::Index>(pixels.size()));
    std::vector<Eigen::Vector2d> floor = predicted;
    for (std::size_t i = 0; i < floor.size(); ++i) floor[i] += sigma_m * z.segment<2>(2 * static_cast<Eigen::Index>(i));
    auto fit = FitRadialFloorModel(pixels, floor, model.lens, 0, &lens);
    if (fit && fit->converged && model.correction_order > 0) {
      fit = FitRadialFloorModel(pixels, floor, model.lens, model.correction_order, &fit->model);
    }
    if (!fit || !fit->converged) continue;
    const Eigen::VectorXd delta = fit->model.Parameters() - theta;
    if (delta.size() == theta.size() && delta.allFinite()) rows.push_back(delta);
  }
  if (rows.size() < 2) return {};
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows.size()), theta.size());
  for (std::size_t k = 0; k < rows.size(); ++k) out.row(static_cast<Eigen::Index>(k)) = rows[k].transpose();
  return out;
}

}  // namespace navcal::core
