#include "core/calibration/floor_model_draws.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>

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

// The refits' errors at the pixels, each refit's map minus the model's, weighted; a refit that
// maps a pixel nowhere (non-finite) is no draw.
void AddRefitErrors(const FloorModel& model, double weight, const std::vector<Eigen::Vector2d>& pixels,
                    std::vector<std::vector<Eigen::Vector2d>>& errors) {
  const Eigen::MatrixXd& deltas = model.refit_deltas;
  errors.resize(static_cast<std::size_t>(deltas.rows()),
                std::vector<Eigen::Vector2d>(pixels.size(), Eigen::Vector2d::Zero()));
  std::vector<Eigen::Vector2d> base;
  for (const auto& p : pixels) base.push_back(model.Map(p));
  for (Eigen::Index k = 0; k < deltas.rows(); ++k) {
    const FloorModel refit = model.ParameterChange(deltas.row(k).transpose());
    auto& error = errors[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < pixels.size(); ++i) error[i] += weight * (refit.Map(pixels[i]) - base[i]);
  }
}

bool HasRefits(const FloorModel& model) {
  const Eigen::MatrixXd& r = model.refit_deltas;
  return model.kind != FloorModelKind::kBlend && r.rows() >= 2 && r.cols() == model.ParameterCount() && r.allFinite();
}

}  // namespace

FloorModelErrorDraws::FloorModelErrorDraws(const FloorModel& model, const std::vector<Eigen::Vector2d>& pixels) {
  const bool polynomial = model.kind == FloorModelKind::kPolynomial;
  std::vector<std::vector<Eigen::Vector2d>> refits;
  if (model.kind == FloorModelKind::kBlend) {
    const auto rows = model.parts.empty() ? 0 : model.parts.front().refit_deltas.rows();
    for (std::size_t k = 0; k < model.parts.size(); ++k) {
      if (!HasRefits(model.parts[k]) || model.parts[k].refit_deltas.rows() != rows) return;
      AddRefitErrors(model.parts[k], model.weights[k], pixels, refits);
    }
  } else if (!polynomial && HasRefits(model)) {
    AddRefitErrors(model, 1.0, pixels, refits);
  }
  for (auto& draw : refits) {
    bool finite = true;
    for (const auto& e : draw) finite = finite && e.allFinite();
    if (finite) refit_errors_.push_back(std::move(draw));
  }
  if (refit_errors_.size() >= 2) {
    valid_ = true;
    return;
  }
  refit_errors_.clear();
  if (model.kind == FloorModelKind::kBlend) return;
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

std::vector<Eigen::MatrixXd> RefitDeltas(const std::vector<const FloorModel*>& models, double sigma_m,
                                         const std::vector<Eigen::Vector2d>& pixels, int count, std::uint64_t seed) {
  if (!(sigma_m > 0.0) || count < 2 || pixels.empty() || models.empty()) return {};
  const auto n = static_cast<Eigen::Index>(pixels.size());
  // What each model needs once: a polynomial's design (QR of its terms); a radial model's
  // predictions, lens part and parameters.
  struct Prepared {
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> design;
    std::vector<Eigen::Vector2d> predicted;
    RadialFloorModel lens;  // the lens part alone, where the refits start
    Eigen::VectorXd theta;
  };
  std::vector<Prepared> prepared(models.size());
  for (std::size_t m = 0; m < models.size(); ++m) {
    const FloorModel& model = *models[m];
    if (model.kind == FloorModelKind::kBlend) return {};
    Prepared& p = prepared[m];
    if (model.kind == FloorModelKind::kPolynomial) {
      const Eigen::Index terms = PolynomialTermCount(model.polynomial.order);
      Eigen::MatrixXd a(n, terms);
      for (Eigen::Index i = 0; i < n; ++i)
        a.row(i) = PolynomialTerms(model.polynomial.normalization.Apply(pixels[static_cast<std::size_t>(i)]),
                                   model.polynomial.order)
                       .transpose();
      p.design.compute(a);
    } else {
      for (const auto& px : pixels) p.predicted.push_back(model.Map(px));
      p.lens = model.radial;
      p.lens.correction_order = 0;
      p.lens.correction.resize(0, 2);
      p.theta = model.radial.Parameters();
    }
  }
  std::mt19937_64 rng(seed);
  std::vector<std::vector<Eigen::VectorXd>> rows(models.size());
  for (int k = 0; k < count; ++k) {
    const Eigen::VectorXd z = StandardNormals(rng, 2 * n);
    std::vector<Eigen::VectorXd> deltas;
    for (std::size_t m = 0; m < models.size() && deltas.size() == m; ++m) {
      const FloorModel& model = *models[m];
      const Prepared& p = prepared[m];
      if (model.kind == FloorModelKind::kPolynomial) {
        // Linear: the refit's change is the least-squares fit of the noise alone.
        Eigen::MatrixX2d noise(n, 2);
        for (Eigen::Index i = 0; i < n; ++i) noise.row(i) = sigma_m * z.segment<2>(2 * i).transpose();
        const Eigen::MatrixX2d change = p.design.solve(noise);
        Eigen::VectorXd delta(2 * change.rows());
        delta << change.col(0), change.col(1);
        deltas.push_back(delta);
        continue;
      }
      std::vector<Eigen::Vector2d> floor = p.predicted;
      for (Eigen::Index i = 0; i < n; ++i) floor[static_cast<std::size_t>(i)] += sigma_m * z.segment<2>(2 * i);
      auto fit = FitRadialFloorModel(pixels, floor, model.radial.lens, 0, &p.lens);
      if (fit && fit->converged && model.radial.correction_order > 0) {
        fit = FitRadialFloorModel(pixels, floor, model.radial.lens, model.radial.correction_order, &fit->model);
      }
      if (!fit || !fit->converged) break;
      const Eigen::VectorXd delta = fit->model.Parameters() - p.theta;
      if (delta.size() != p.theta.size() || !delta.allFinite()) break;
      deltas.push_back(delta);
    }
    if (deltas.size() != models.size()) continue;  // this copy is dropped for every model
    for (std::size_t m = 0; m < models.size(); ++m) rows[m].push_back(std::move(deltas[m]));
  }
  if (rows.front().size() < 2) return {};
  std::vector<Eigen::MatrixXd> out;
  for (const auto& r : rows) {
    Eigen::MatrixXd matrix(static_cast<Eigen::Index>(r.size()), r.front().size());
    for (std::size_t k = 0; k < r.size(); ++k) matrix.row(static_cast<Eigen::Index>(k)) = r[k].transpose();
    out.push_back(std::move(matrix));
  }
  return out;
}

}  // namespace navcal::core
