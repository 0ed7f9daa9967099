#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/floor_polynomial.hpp"

namespace navcal::core {

/// The physically modelled alternative to a polynomial: radial undistortion about a centre, then a
/// plane-to-plane homography.
///   q = (p - c) / s,  u = p + (p - c) (k1 |q|^2 + k2 |q|^4)         (undistorted pixel)
///   floor = dehom(H [n(u); 1]),  n(u) = (u - n_c) / s               (h33 = 1)
/// with s and n_c the pixel normalisation. 12 parameters: H (8), k1, k2, c (2). It absorbs what a
/// lens and a tilted camera do to a plane, which no polynomial of low order can (radial distortion
/// is odd in r).
struct RadialFloorModel {
  PixelNormalization normalization;
  Eigen::Matrix3d floor_from_undistorted = Eigen::Matrix3d::Identity();  ///< H, floor in metres
  double k1 = 0.0;
  double k2 = 0.0;
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  ///< distortion centre, pixels

  static constexpr int kParameterCount = 12;
  Eigen::Vector2d Map(const Eigen::Vector2d& pixel_in_image) const;
  /// Parameter vector [h11 h12 h13 h21 h22 h23 h31 h32 k1 k2 cx cy] and back.
  Eigen::VectorXd Parameters() const;
  void SetParameters(const Eigen::VectorXd& theta);
};

/// A fitted radial model with what the LM solve leaves: residuals and the Jacobian.
struct RadialFit {
  RadialFloorModel model;
  /// d residual / d theta, rows (x0, y0, x1, y1, ..., then the two rows of the weak prior on the
  /// distortion centre), columns as Parameters()
  Eigen::MatrixXd jacobian;
  bool converged = false;
};

/// Fits the radial model to pixel -> floor (metres) pairs; nullopt when there are too few points
/// (fewer than 8) or the initial homography is degenerate (collinear points).
std::optional<RadialFit> FitRadialFloorModel(const std::vector<Eigen::Vector2d>& pixels,
                                             const std::vector<Eigen::Vector2d>& floor_m);

}  // namespace navcal::core
