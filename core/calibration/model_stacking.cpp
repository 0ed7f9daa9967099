#include "core/calibration/model_stacking.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>

namespace navcal::core {

double LooRms(const ModelFit& fit, const std::vector<bool>& judged) {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < fit.loo_residuals_m.size(); ++i) {
    if (!judged.empty() && !judged[i]) continue;
    sum += fit.loo_residuals_m[i].squaredNorm();
    ++count;
  }
  return count == 0 ? 0.0 : std::sqrt(sum / static_cast<double>(count));
}

Eigen::VectorXd StackingWeights(const std::vector<const ModelFit*>& models, const std::vector<bool>& judged) {
  const auto m = static_cast<Eigen::Index>(models.size());
  if (m == 0) return {};
  std::vector<std::size_t> rows;
  for (std::size_t i = 0; i < models.front()->loo_residuals_m.size(); ++i) {
    if (judged.empty() || judged[i]) rows.push_back(i);
  }
  const auto n = static_cast<Eigen::Index>(rows.size());
  Eigen::MatrixXd r(2 * n, m);
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < n; ++i)
      r.block<2, 1>(2 * i, j) = models[static_cast<std::size_t>(j)]->loo_residuals_m[rows[static_cast<std::size_t>(i)]];
  const Eigen::MatrixXd gram = r.transpose() * r;
  std::vector<Eigen::Index> active;
  for (Eigen::Index j = 0; j < m; ++j) active.push_back(j);
  Eigen::VectorXd w = Eigen::VectorXd::Zero(m);
  while (!active.empty()) {
    // min w^T G w subject to sum w = 1 over the active models: [G 1; 1^T 0] [w; l] = [0; 1].
    const auto k = static_cast<Eigen::Index>(active.size());
    Eigen::MatrixXd kkt = Eigen::MatrixXd::Zero(k + 1, k + 1);
    for (Eigen::Index a = 0; a < k; ++a) {
      for (Eigen::Index c = 0; c < k; ++c)
        kkt(a, c) = gram(active[static_cast<std::size_t>(a)], active[static_cast<std::size_t>(c)]);
      kkt(a, k) = kkt(k, a) = 1.0;
    }
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(k + 1);
    rhs[k] = 1.0;
    const Eigen::VectorXd x = kkt.colPivHouseholderQr().solve(rhs);
    if (!x.allFinite()) break;
    const Eigen::Index worst = std::min_element(x.data(), x.data() + k) - x.data();
    if (x[worst] >= 0.0) {
      for (Eigen::Index a = 0; a < k; ++a) w[active[static_cast<std::size_t>(a)]] = x[a];
      return w;
    }
    active.erase(active.begin() + worst);
  }
  // Degenerate (no finite solution): the model with the smallest LOO residuals alone.
  Eigen::Index best = 0;
  for (Eigen::Index j = 1; j < m; ++j)
    if (gram(j, j) < gram(best, best)) best = j;
  w.setZero();
  w[best] = 1.0;
  return w;
}

ModelFit BlendFit(const std::vector<const ModelFit*>& models, const Eigen::VectorXd& weights) {
  std::vector<const ModelFit*> parts;
  std::vector<double> w;
  double total = 0.0;
  for (std::size_t k = 0; k < models.size(); ++k) {
    const double wk = weights[static_cast<Eigen::Index>(k)];
    if (wk < kMinBlendWeight) continue;
    parts.push_back(models[k]);
    w.push_back(wk);
    total += wk;
  }
  if (parts.size() == 1 || !(total > 0.0)) return parts.empty() ? *models.front() : *parts.front();
  for (double& wk : w) wk /= total;
  ModelFit fit;
  fit.kind = FloorModelKind::kBlend;
  fit.supported = true;
  fit.model.kind = FloorModelKind::kBlend;
  const std::size_t n = parts.front()->residuals_m.size();
  fit.residuals_m.assign(n, Eigen::Vector2d::Zero());
  fit.loo_residuals_m.assign(n, Eigen::Vector2d::Zero());
  fit.leverage.assign(n, 0.0);
  double parameters = 0.0;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    const ModelFit& p = *parts[k];
    fit.model.parts.push_back(p.model);
    fit.model.weights.push_back(w[k]);
    fit.n_coeffs += p.n_coeffs;
    fit.rank += p.rank;
    fit.converged = fit.converged && p.converged;
    fit.condition_number = std::max(fit.condition_number, p.condition_number);
    fit.hull_leverage += w[k] * p.hull_leverage;
    parameters += w[k] * p.effective_parameters;
    for (std::size_t i = 0; i < n; ++i) {
      fit.residuals_m[i] += w[k] * p.residuals_m[i];
      fit.loo_residuals_m[i] += w[k] * p.loo_residuals_m[i];
      fit.leverage[i] += w[k] * p.leverage[i];
    }
  }
  fit.effective_parameters = static_cast<int>(std::lround(parameters));
  double ssr = 0.0, loo = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    ssr += fit.residuals_m[i].squaredNorm();
    loo += fit.loo_residuals_m[i].squaredNorm();
  }
  fit.fit_rms_m = std::sqrt(ssr / static_cast<double>(n));
  fit.loo_rms_m = std::sqrt(loo / static_cast<double>(n));
  const double dof = 2.0 * static_cast<double>(n) - parameters;
  fit.model.sigma_m = dof > 0.0 ? std::sqrt(ssr / dof) : 0.0;
  return fit;
}

}  // namespace navcal::core
