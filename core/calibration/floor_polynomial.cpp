#include "core/calibration/floor_polynomial.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace navcal::core {

int PolynomialTermCount(int order) { return (order + 1) * (order + 2) / 2; }

PixelNormalization PixelNormalization::FromPixels(const std::vector<Eigen::Vector2d>& pixels) {
  PixelNormalization n;
  if (pixels.empty()) return n;
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& p : pixels) mean += p;
  mean /= static_cast<double>(pixels.size());
  double extent = 0.0;
  for (const auto& p : pixels) extent = std::max({extent, std::abs(p.x() - mean.x()), std::abs(p.y() - mean.y())});
  n.cx_px = mean.x();
  n.cy_px = mean.y();
  n.scale_px = extent > 0.0 ? extent : 1.0;
  return n;
}

Eigen::VectorXd PolynomialTerms(const Eigen::Vector2d& q, int order) {
  Eigen::VectorXd terms(PolynomialTermCount(order));
  // Powers once, then products: x^i y^j with i + j = d, i falling.
  std::vector<double> px(order + 1, 1.0), py(order + 1, 1.0);
  for (int k = 1; k <= order; ++k) {
    px[k] = px[k - 1] * q.x();
    py[k] = py[k - 1] * q.y();
  }
  int index = 0;
  for (int d = 0; d <= order; ++d) {
    for (int i = d; i >= 0; --i) terms[index++] = px[i] * py[d - i];
  }
  return terms;
}

std::vector<std::string> PolynomialTermNames(int order) {
  std::vector<std::string> names;
  auto power = [](const char* v, int k) -> std::string {
    if (k == 0) return "";
    return k == 1 ? std::string(v) : std::string(v) + "^" + std::to_string(k);
  };
  for (int d = 0; d <= order; ++d) {
    for (int i = d; i >= 0; --i) {
      const std::string a = power("x", i), b = power("y", d - i);
      names.push_back(d == 0 ? "1" : a.empty() ? b : b.empty() ? a : a + "*" + b);
    }
  }
  return names;
}

Eigen::Vector2d FloorPolynomial::Map(const Eigen::Vector2d& pixel_in_image) const {
  const Eigen::VectorXd terms = PolynomialTerms(normalization.Apply(pixel_in_image), order);
  return coefficients.transpose() * terms;
}

}  // namespace navcal::core
