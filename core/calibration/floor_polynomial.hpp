#pragma once

#include <vector>

#include <Eigen/Core>

namespace navcal::core {

/// Number of monomials x^i y^j with i + j <= order: (t + 1)(t + 2) / 2 (3, 6, 10, 15, 21, ...).
int PolynomialTermCount(int order);
/// Lowest and highest order a floor polynomial may have.
inline constexpr int kMinPolynomialOrder = 1;
inline constexpr int kMaxPolynomialOrder = 8;

/// Centre and scale that bring pixel coordinates to about [-1, 1] before monomials are formed,
/// so that x^8 of a 640-pixel image stays well conditioned.
struct PixelNormalization {
  double cx_px = 0.0;     ///< centre, pixels
  double cy_px = 0.0;     ///< centre, pixels
  double scale_px = 1.0;  ///< half-extent, pixels (> 0)

  /// Centre at the mean, scale to the largest absolute deviation of either axis.
  static PixelNormalization FromPixels(const std::vector<Eigen::Vector2d>& pixels);
  Eigen::Vector2d Apply(const Eigen::Vector2d& pixel) const {
    return {(pixel.x() - cx_px) / scale_px, (pixel.y() - cy_px) / scale_px};
  }
};

/// The monomials of a normalised point in a fixed order: by total degree d = 0..order, and within
/// a degree by falling power of x: 1, x, y, x^2, xy, y^2, x^3, x^2y, ...
Eigen::VectorXd PolynomialTerms(const Eigen::Vector2d& normalized, int order);
/// Human-readable names of the terms in the same order ("1", "x", "y", "x^2", "x*y", ...).
std::vector<std::string> PolynomialTermNames(int order);

/// x' = sum_k a_k x^i y^j, y' = sum_k b_k x^i y^j over i + j <= order (the paper's model), on
/// normalised pixel coordinates. Floor coordinates in metres.
struct FloorPolynomial {
  int order = 1;
  PixelNormalization normalization;
  Eigen::MatrixX2d coefficients;  ///< one row per term, columns (x, y), metres

  /// Floor point of a pixel, metres.
  Eigen::Vector2d Map(const Eigen::Vector2d& pixel_in_image) const;
};

}  // namespace navcal::core
