#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::tools {

/// One `orders` row of the calibration JSON: {order, n_coeffs, fit_rms_mm, loo_rms_mm,
/// condition_number, model, rank, supported, note}; figures the fit cannot support are null.
nlohmann::json ModelFitJson(const core::ModelFit& fit);

/// The `calibrate --json` report (DESIGN.md keys): chosen_order, orders, points, outliers, plus
/// chosen_model, chosen (a row like those in orders) and radial.
nlohmann::json CalibrationJson(const core::FloorCalibrationResult& result,
                               const std::vector<core::ReferencePoint>& points);

/// The human-readable table `navcal calibrate` prints.
std::string CalibrationText(const core::FloorCalibrationResult& result,
                            const std::vector<core::ReferencePoint>& points);

}  // namespace navcal::tools
