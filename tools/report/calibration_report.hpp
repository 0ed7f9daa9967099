#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/calibration/floor_calibration.hpp"
#include "tools/report/report_json.hpp"

namespace navcal::tools {

/// The control-point figures of one model (a simulated run only): RMS distance of the mapped
/// control pixels to their measured and to their exact floor positions, mm; null when the model
/// was not fitted or there are no control points.
struct ControlFigures {
  std::optional<double> control_rms_mm;
  std::optional<double> control_rms_truth_mm;
};

/// One `orders` row of the calibration report (docs/design.md keys); figures the fit cannot support are null.
struct ModelFitReport {
  std::string model = "poly";                  ///< "poly", "radial" or "blend"
  std::string name;                            ///< "poly2", "radial", "radial5", "radial5+poly3", "blend"
  std::optional<int> order;                    ///< polynomial order; null for the radial model
  int n_coeffs = 0;                            ///< coefficients per axis
  bool supported = false;                      ///< false: the data cannot determine this model
  bool ill_conditioned = false;                ///< fitted, but barely determined
  int rank = 0;                                ///< numerical rank of the design matrix
  std::optional<double> fit_rms_mm;            ///< RMS residual over the inliers, mm
  std::optional<double> loo_rms_mm;            ///< leave-one-out RMS, mm
  std::optional<double> interior_loo_rms_mm;   ///< the same over the points inside the hull of the others; null: none
  std::optional<double> condition_number;      ///< of the normalised design matrix
  std::optional<double> hull_leverage;         ///< mean predictive leverage over the points' hull
  std::optional<std::string> note;             ///< why unsupported or ill-conditioned
  std::optional<ControlFigures> control;       ///< `navcal run` only: control_rms_mm, control_rms_truth_mm
  std::optional<double> paper_control_rms_mm;  ///< only when the scenario declares the paper's figures
  /// A blend only: its parts' names and weights, in the file's order ("blend": [{name, weight}]).
  std::vector<std::pair<std::string, double>> blend;
};

/// One `points` row: a reference point and its residuals under the chosen model.
struct CalibrationPointReport {
  std::string id;
  double px = 0.0;
  double py = 0.0;
  double x_mm = 0.0;
  double y_mm = 0.0;
  std::optional<double> residual_mm;
  std::optional<double> loo_residual_mm;
  bool outlier = false;
  bool interior = false;  ///< an inlier inside the hull of the other inliers (its LOO residual is no extrapolation)
};

/// Detection counts of the simulated calibration procedure.
struct CalibrationDetection {
  std::int64_t frames = 0;         ///< frames rendered
  std::int64_t led_frames = 0;     ///< frames in which the LED was detected
  std::int64_t false_markers = 0;  ///< detections that are not the LED
};

/// What the simulated calibration procedure measured (a simulated run only).
struct CalibrationProcedureReport {
  std::size_t reference_points = 0;         ///< reference points with a detection
  std::size_t control_points = 0;           ///< control points with a detection
  std::vector<std::string> missing_points;  ///< ids of points where no marker was detected
  CalibrationDetection detection;
};

/// The `calibrate --json` report and report.json's `calibration` (docs/design.md keys): chosen_order,
/// chosen_model, chosen, orders, radial, points, outliers; in a simulated run also the procedure's
/// counts (reference_points, control_points, missing_points, detection) at the same level.
struct CalibrationReport {
  std::optional<int> chosen_order;  ///< null when the radial model is chosen
  std::string chosen_model = "poly";
  ModelFitReport chosen;
  std::vector<ModelFitReport> orders;
  std::optional<ModelFitReport> radial;
  std::vector<ModelFitReport> lens_models;  ///< radial5 and radial5 with polynomial corrections
  std::string best_model;                   ///< the model outliers were judged against (lowest LOO)
  std::vector<CalibrationPointReport> points;
  std::vector<std::string> outliers;      ///< ids
  std::vector<std::string> model_errors;  ///< ids the chosen model misses although the best explains them
  bool blend_judged_inside = false;       ///< model auto's blend judged by the interior points' LOO residuals
  std::optional<CalibrationProcedureReport> procedure;
};

/// The row of one fitted model (no control figures).
ModelFitReport MakeModelFitReport(const core::ModelFit& fit);

/// The report of a fit to `points` (the points it was given, in order).
CalibrationReport MakeCalibrationReport(const core::FloorCalibrationResult& result,
                                        const std::vector<core::ReferencePoint>& points);

/// The human-readable table `navcal calibrate` prints.
std::string CalibrationText(const core::FloorCalibrationResult& result,
                            const std::vector<core::ReferencePoint>& points);

void to_json(nlohmann::json& j, const ModelFitReport& r);
void from_json(const nlohmann::json& j, ModelFitReport& r);
void to_json(nlohmann::json& j, const CalibrationReport& r);
void from_json(const nlohmann::json& j, CalibrationReport& r);
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CalibrationPointReport, id, px, py, x_mm, y_mm, residual_mm,
                                                loo_residual_mm, outlier, interior)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CalibrationDetection, frames, led_frames, false_markers)

}  // namespace navcal::tools
