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

/// The two families of pixel -> floor model, and a blend of models of either.
enum class FloorModelKind { kPolynomial, kRadial, kBlend };

/// Which models a calibration may choose from.
enum class FloorModelChoice {
  kAuto,        ///< polynomial orders and the radial family, by leave-one-out error
  kPolynomial,  ///< polynomial orders only
  kRadial,      ///< the radial family only (radial, radial5, radial5 with a polynomial correction)
};

/// "auto", "poly" or "radial" (the words of `--model` and of scenario files); throws InputError otherwise.
FloorModelChoice ParseFloorModelChoice(const std::string& text);

/// A pixel -> floor model with what is needed to say how sure it is at any pixel.
struct FloorModel {
  FloorModelKind kind = FloorModelKind::kPolynomial;
  FloorPolynomial polynomial;  ///< when kind == kPolynomial
  RadialFloorModel radial;     ///< when kind == kRadial
  /// kBlend: the stacked models (each polynomial or radial, with their own covariance, sigma and
  /// refits) and their weights (>= 0, summing to 1); the blend maps a pixel to sum w_k part_k(pixel).
  std::vector<FloorModel> parts;
  std::vector<double> weights;
  /// Polynomial: (A^T A)^-1 of the normalised design matrix (terms x terms), shared by both axes.
  /// Radial: (J^T J)^+ (parameters x parameters).
  Eigen::MatrixXd unscaled_covariance;
  double sigma_m = 0.0;  ///< residual standard deviation per axis (pooled over x and y), metres
  /// The parameter changes (one row per refit, columns as ParameterChange() takes them) of refits
  /// to the model's own predictions at the reference pixels plus fresh noise (RefitDeltas). A
  /// radial model and a blend's parts have them; a polynomial alone needs none (its first-order
  /// draws are exact). A blend's parts share their rows: row k of every part is one refit of the
  /// whole blend on the same noisy table.
  Eigen::MatrixXd refit_deltas;

  /// Floor position of a pixel, metres.
  Eigen::Vector2d Map(const Eigen::Vector2d& pixel_in_image) const;
  /// Predicted variance of Map() at a pixel per axis in units of sigma^2: the leverage a new point
  /// there would have (about parameters / points inside a well-covered area, > 1 where the model
  /// knows less than one measurement tells).
  Eigen::Vector2d PredictionLeverage(const Eigen::Vector2d& pixel_in_image) const;
  /// Predicted standard error of Map() at a pixel per axis, metres: sigma * sqrt(leverage).
  Eigen::Vector2d StandardError(const Eigen::Vector2d& pixel_in_image) const;
  /// Number of fitted parameters (both axes together; a blend's: its parts').
  int ParameterCount() const;
  std::string Name() const;  ///< "poly2", "radial", "radial5", "radial5+poly3", "blend"
  /// A polynomial or radial model with its parameters moved by `delta` (ParameterCount() long): a
  /// polynomial's x coefficients then its y coefficients, a radial model's RadialFloorModel::Parameters().
  FloorModel ParameterChange(const Eigen::VectorXd& delta) const;
};

/// One candidate model fitted to the inliers, with its quality figures.
struct ModelFit {
  FloorModelKind kind = FloorModelKind::kPolynomial;
  int order = 0;                 ///< polynomial order; 0 for the radial family
  int n_coeffs = 0;              ///< coefficients per axis (polynomial) or parameters / 2 (radial)
  bool supported = false;        ///< false: the data cannot determine this model (see note)
  bool ill_conditioned = false;  ///< fitted, but the points barely determine it (never chosen by auto)
  bool converged = true;         ///< false when the radial model's Levenberg-Marquardt solve did not converge
  std::string note;              ///< why unsupported or ill-conditioned; empty when sound
  int rank = 0;                  ///< numerical rank of the design matrix (per axis) / Jacobian
  int effective_parameters = 0;  ///< parameters the data determine, both axes: 2 rank / rank
  double condition_number = 0.0;
  /// Mean predictive leverage over the convex hull of the points (FloorModel::PredictionLeverage
  /// on a probe grid): held-out points between the reference points see an error variance of about
  /// sigma^2 (1 + this). 0.3 on the paper grid at order 2; thousands on three rows at order 3.
  double hull_leverage = 0.0;
  double fit_rms_m = 0.0;  ///< RMS of the residual vectors' lengths over the inliers, metres
  double loo_rms_m = 0.0;  ///< the same for leave-one-out residuals
  /// The same over the inliers inside the hull of the others (FloorCalibrationResult::interior): at a
  /// hull vertex a leave-one-out residual is an extrapolation, between the points it is not. 0: none.
  double interior_loo_rms_m = 0.0;
  std::vector<Eigen::Vector2d> residuals_m;      ///< per input point: model - measured (outliers too)
  std::vector<Eigen::Vector2d> loo_residuals_m;  ///< per input point; for outliers = residual
  std::vector<double> leverage;                  ///< per input point: h_ii (per axis); 0 for outliers
  FloorModel model;
};

/// How to calibrate.
struct FloorCalibrationConfig {
  FloorModelChoice model = FloorModelChoice::kAuto;  ///< which models may be chosen
  int order = 0;  ///< polynomial order 1..8 (model kPolynomial); 0 = chosen by leave-one-out error
  /// A point is an outlier when its standardised LOO residual exceeds k robust sigmas of the model
  /// that fits best, with k = max(outlier_k, sqrt(2 ln(n / family_wise_alpha))) for n points...
  double outlier_k = 5.0;
  double family_wise_alpha = 0.01;    ///< ...so that a clean table of any size loses a point this rarely
  double outlier_min_m = 0.005;       ///< ...and its LOO residual exceeds this (5 mm: above rangefinder noise)
  double max_outlier_fraction = 0.2;  ///< never flag more than this share of the points
  double max_condition_number = 1e6;  ///< above this (normalised design) a model is ill-conditioned
  /// Above this mean predictive leverage over the points' hull a model is ill-conditioned: between
  /// the reference points it would know less than a single measurement tells.
  double max_hull_leverage = 1.0;
  /// Refits of the chosen model for its error draws (FloorModel::refit_deltas, the drift interval's
  /// calibration share); 0: none (draws fall back to first order), else 2..1000.
  int refits = 40;

  /// Throws InputError naming the field and its value when a setting is out of range.
  void Validate() const;
};

/// Everything a calibration run finds.
struct FloorCalibrationResult {
  std::vector<ModelFit> orders;       ///< polynomial orders 1..8 (unsupported ones included)
  std::optional<ModelFit> radial;     ///< the classic radial model (k1, k2)
  std::vector<ModelFit> lens_models;  ///< radial5 and radial5 with polynomial corrections of order 2..4
  ModelFit chosen;                    ///< the model navcal picked (or the one asked for)
  std::string best_model;             ///< name of the model the outliers were judged against (lowest LOO)
  double outlier_limit_m = 0.0;       ///< the standardised LOO residual above which a point is an outlier
  std::vector<bool> outlier;          ///< per input point
  std::vector<std::string> outlier_ids;
  /// Inliers the chosen model misses by more than the outlier limit although the best model explains
  /// them: model error (typically at the edges), reported, not removed.
  std::vector<std::string> model_error_ids;
  std::vector<Eigen::Vector2d> hull_px;  ///< convex hull of the inlier reference pixels
  /// Per input point: an inlier inside hull_px by at least a quarter of the inliers' mean spacing, so
  /// inside the hull of the others (hull vertices and the points along its edges are not).
  std::vector<bool> interior;
  /// Model auto judged its blend by the interior points' leave-one-out residuals (at least
  /// kMinInteriorPoints of them), not by every point's.
  bool blend_judged_inside = false;
  std::size_t inliers = 0;
};

/// Fits every polynomial order 1..8 and the radial family to the points, rejects gross outliers by
/// their leave-one-out residuals against the model that fits best, and chooses a model. Throws
/// InputError for input that cannot give a calibration (too few or degenerate points, duplicates
/// with different floor positions, an explicit order the data cannot support, a bad config).
FloorCalibrationResult CalibrateFloor(const std::vector<ReferencePoint>& points, const FloorCalibrationConfig& config);

/// Fits one polynomial order to the given points (all treated as inliers); `config` gives the
/// limits on condition number and hull leverage.
ModelFit FitPolynomialOrder(const std::vector<ReferencePoint>& points, int order,
                            const FloorCalibrationConfig& config = {});
/// Fits a radial model (lens terms, polynomial correction of `correction_order`, 0 = none), from
/// `start` when given; `supported` false with a note when it cannot be fitted.
ModelFit FitRadial(const std::vector<ReferencePoint>& points, LensTerms lens = LensTerms::kRadial2,
                   int correction_order = 0, const FloorCalibrationConfig& config = {},
                   const RadialFloorModel* start = nullptr);

/// True when a pixel lies inside (or within `margin_px` of) a convex polygon.
bool InsideHull(const std::vector<Eigen::Vector2d>& hull_px, const Eigen::Vector2d& pixel, double margin_px = 0.5);

}  // namespace navcal::core
