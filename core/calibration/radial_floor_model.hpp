#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/floor_polynomial.hpp"

namespace navcal::core {

/// Which lens terms the radial model fits (a closed set).
enum class LensTerms {
  kRadial2,  ///< k1, k2: the classic two-term radial model
  kBrown5,   ///< k1, k2, k3 and the tangential p1, p2 (Brown-Conrady, as OpenCV's default)
};

/// Highest order of the polynomial correction a radial model may carry.
inline constexpr int kMaxCorrectionOrder = 4;

/// The physically modelled alternative to a polynomial: lens undistortion about a centre, then a
/// plane-to-plane homography, then (optionally) a low-order polynomial of what is left.
///   q = (p - c) / s,  u = p + (p - c)(k1 |q|^2 + k2 |q|^4 + k3 |q|^6) + s T(q)     (undistorted pixel)
///   T(q) = (2 p1 qx qy + p2 (|q|^2 + 2 qx^2), p1 (|q|^2 + 2 qy^2) + 2 p2 qx qy)  (tangential)
///   floor = dehom(H [n(u); 1]) + C^T m(n(p)),  n(.) = (. - n_c) / s          (h33 = 1)
/// with s and n_c the pixel normalisation and m the monomials of degree 2..correction_order (the
/// lower degrees are the homography's). Parameters: H (8), the lens terms (2 or 5), c (2), C.
/// It absorbs what a lens and a tilted camera do to a plane, which no polynomial of low order can
/// (radial distortion is odd in r); the correction takes what the lens terms cannot follow.
struct RadialFloorModel {
  PixelNormalization normalization;
  Eigen::Matrix3d floor_from_undistorted = Eigen::Matrix3d::Identity();  ///< H, floor in metres
  LensTerms lens = LensTerms::kRadial2;
  double k1 = 0.0;
  double k2 = 0.0;
  double k3 = 0.0;                                      ///< kBrown5 only
  double p1 = 0.0;                                      ///< kBrown5 only
  double p2 = 0.0;                                      ///< kBrown5 only
  Eigen::Vector2d centre_px = Eigen::Vector2d::Zero();  ///< distortion centre, pixels
  int correction_order = 0;                             ///< 0 (none) or 2..kMaxCorrectionOrder
  Eigen::MatrixX2d correction;                          ///< one row per monomial of degree 2..correction_order, metres

  /// Number of parameters: 12 for the classic model, up to 15 + 2 * 12.
  int ParameterCount() const;
  /// Number of correction monomials per axis: terms of degree 2..correction_order.
  int CorrectionTermCount() const;
  /// "radial" (k1, k2), "radial5" (k1..k3, p1, p2), with "+poly3" for a correction of order 3.
  std::string Name() const;

  Eigen::Vector2d Map(const Eigen::Vector2d& pixel_in_image) const;
  /// Map() and its analytic derivative in the parameters (2 x ParameterCount(), as Parameters()).
  Eigen::Vector2d Map(const Eigen::Vector2d& pixel_in_image, Eigen::Matrix<double, 2, Eigen::Dynamic>* d_theta) const;
  /// Parameter vector [h11 h12 h13 h21 h22 h23 h31 h32, k1 k2 (k3 p1 p2), cx cy, C(:,x), C(:,y)] and back.
  Eigen::VectorXd Parameters() const;
  void SetParameters(const Eigen::VectorXd& theta);
};

/// A fitted radial model with what the LM solve leaves: residuals and the Jacobian.
struct RadialFit {
  RadialFloorModel model;
  /// d residual / d theta, rows (x0, y0, x1, y1, ..., then the two rows of the weak prior on the
  /// distortion centre), columns as Parameters()
  Eigen::MatrixXd jacobian;
  bool converged = false;        ///< the Levenberg-Marquardt solve stopped by a tolerance
  int iterations = 0;            ///< of the Levenberg-Marquardt solve
  double gradient_cosine = 0.0;  ///< its MINPACK orthogonality measure at the solution (0: exact minimum)
};

/// Minimum number of points a radial model is fitted to.
inline constexpr int kMinRadialPoints = 8;

/// Fits a radial model with the given lens terms and correction order to pixel -> floor (metres)
/// pairs, starting from `start` when given (same normalisation expected), else from a linear
/// homography; nullopt when there are too few points or the initial homography is degenerate.
std::optional<RadialFit> FitRadialFloorModel(const std::vector<Eigen::Vector2d>& pixels,
                                             const std::vector<Eigen::Vector2d>& floor_m,
                                             LensTerms lens = LensTerms::kRadial2, int correction_order = 0,
                                             const RadialFloorModel* start = nullptr);

}  // namespace navcal::core
