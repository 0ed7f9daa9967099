#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/floor_polynomial.hpp"
#include "core/calibration/radial_floor_model.hpp"

namespace navcal::core {

/// One reference point: where the marker was seen and where it really was on the floor.
struct ReferencePoint {
  std::string id;                    ///< from the table's id column, or the 1-based row number
  Eigen::Vector2d pixel_in_image;    ///< marker centre, pixels (OpenCV convention)
  Eigen::Vector2d point_in_floor_m;  ///< measured floor position, metres
};

enum class FloorModelKind { kPolynomial, kRadial };

/// A pixel -> floor model with what is needed to say how sure it is at any pixel.
struct FloorModel {
  FloorModelKind kind = FloorModelKind::kPolynomial;
  FloorPolynomial polynomial;  ///< when kind == kPolynomial
  RadialFloorModel radial;     ///< when kind == kRadial
  /// Polynomial: (A^T A)^-1 of the normalised design matrix (terms x terms), shared by both axes.
  /// Radial: (J^T J)^-1 (parameters x parameters).
  Eigen::MatrixXd unscaled_covariance;
  double sigma_m = 0.0;  ///< residual standard deviation per axis (pooled over x and y), metres

  /// Floor position of a pixel, metres.
  Eigen::Vector2d Map(const Eigen::Vector2d& pixel_in_image) const;
  /// Predicted standard error of Map() at a pixel per axis, metres (from the fit covariance).
  Eigen::Vector2d StandardError(const Eigen::Vector2d& pixel_in_image) const;
  /// Number of fitted parameters (both axes together).
  int ParameterCount() const;
  std::string Name() const;  ///< "poly2", "radial"
};

/// One candidate model fitted to the inliers, with its quality figures.
struct ModelFit {
  FloorModelKind kind = FloorModelKind::kPolynomial;
  int order = 0;                 ///< polynomial order; 0 for the radial model
  int n_coeffs = 0;              ///< coefficients per axis (polynomial) or parameters / 2 (radial)
  bool supported = false;        ///< false: the data cannot determine this model (see note)
  bool ill_conditioned = false;  ///< fitted, but the points barely determine some terms
  std::string note;              ///< why unsupported or ill-conditioned; empty when sound
  int rank = 0;                  ///< numerical rank of the design matrix / Jacobian
  double condition_number = 0.0;
  double fit_rms_m = 0.0;                        ///< RMS of the residual vectors' lengths over the inliers, metres
  double loo_rms_m = 0.0;                        ///< the same for leave-one-out residuals
  std::vector<Eigen::Vector2d> residuals_m;      ///< per input point: model - measured (outliers too)
  std::vector<Eigen::Vector2d> loo_residuals_m;  ///< per input point; for outliers = residual
  FloorModel model;
};

/// How to calibrate.
struct FloorCalibrationConfig {
  std::string model = "auto";         ///< "poly", "radial" or "auto" (polynomial orders and radial by LOO)
  int order = 0;                      ///< polynomial order 1..8; 0 = chosen by leave-one-out error
  double outlier_k = 5.0;             ///< a point is an outlier when its LOO residual exceeds k robust sigmas...
  double outlier_min_m = 0.005;       ///< ...and this absolute length (5 mm: above laser-rangefinder noise)
  double max_outlier_fraction = 0.2;  ///< never flag more than this share of the points
  double max_condition_number = 1e6;  ///< above this (normalised design) an order is ill-conditioned
};

/// Everything a calibration run finds.
struct FloorCalibrationResult {
  std::vector<ModelFit> orders;    ///< polynomial orders 1..8 (unsupported ones included)
  std::optional<ModelFit> radial;  ///< the radial model, when it was asked for and could be fitted
  ModelFit chosen;                 ///< the model navcal picked (or the one asked for)
  std::vector<bool> outlier;       ///< per input point
  std::vector<std::string> outlier_ids;
  std::vector<Eigen::Vector2d> hull_px;  ///< convex hull of the inlier reference pixels
  std::size_t inliers = 0;
};

/// Fits every polynomial order 1..8 (and the radial model) to the points, rejects gross outliers
/// by their leave-one-out residuals, and chooses a model. Throws InputError for input that cannot
/// give a calibration (too few or degenerate points, duplicates with different floor positions, an
/// explicit order the data cannot support).
FloorCalibrationResult CalibrateFloor(const std::vector<ReferencePoint>& points, const FloorCalibrationConfig& config);

/// Fits one polynomial order to the given points (all treated as inliers).
ModelFit FitPolynomialOrder(const std::vector<ReferencePoint>& points, int order, double max_condition_number);
/// Fits the radial model; `supported` false with a note when it cannot be fitted.
ModelFit FitRadial(const std::vector<ReferencePoint>& points);

/// True when a pixel lies inside (or within `margin_px` of) a convex polygon.
bool InsideHull(const std::vector<Eigen::Vector2d>& hull_px, const Eigen::Vector2d& pixel, double margin_px = 0.5);

}  // namespace navcal::core
