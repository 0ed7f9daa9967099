#include "core/evaluation/allan.hpp"

#include <algorithm>
#include <cmath>

namespace navcal::core {

std::vector<AllanPoint> AllanDeviation(const std::vector<double>& rate, double period_s, int points_per_decade) {
  std::vector<AllanPoint> out;
  const std::size_t n = rate.size();
  if (n < 3 || !(period_s > 0.0)) return out;
  std::vector<double> theta(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) theta[i + 1] = theta[i] + rate[i] * period_s;
  const std::size_t big_n = n + 1;
  std::size_t last = 0;
  for (int step = 0;; ++step) {
    const auto m = static_cast<std::size_t>(std::floor(std::pow(10.0, static_cast<double>(step) / points_per_decade)));
    if (m <= last) continue;
    if (2 * m >= big_n || m > n / 3) break;
    last = m;
    const double tau = static_cast<double>(m) * period_s;
    double sum = 0.0;
    const std::size_t terms = big_n - 2 * m;
    for (std::size_t k = 0; k < terms; ++k) {
      const double d = theta[k + 2 * m] - 2.0 * theta[k + m] + theta[k];
      sum += d * d;
    }
    out.push_back({tau, std::sqrt(sum / (2.0 * tau * tau * static_cast<double>(terms))), terms});
  }
  return out;
}

GyroNoise GyroNoiseFromAllan(const std::vector<AllanPoint>& curve) {
  GyroNoise g;
  if (curve.empty()) return g;
  const double tau_max = curve.back().tau_s;
  double sum = 0.0;
  int count = 0;
  for (const auto& p : curve)
    if (p.tau_s <= tau_max / 10.0) sum += std::log(p.adev * std::sqrt(p.tau_s)), ++count;
  // White rate noise gives sigma = N / sqrt(tau): log N is the mean of log(sigma sqrt(tau)).
  if (count > 0) g.angle_random_walk = std::exp(sum / count);
  const auto it = std::min_element(curve.begin(), curve.end(),
                                   [](const AllanPoint& a, const AllanPoint& b) { return a.adev < b.adev; });
  g.bias_instability = it->adev / 0.664;
  g.bias_instability_tau_s = it->tau_s;
  return g;
}

}  // namespace navcal::core
