#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/evaluation/evaluation.hpp"

namespace navcal::tools {

/// The evaluation part of report.json (DESIGN.md keys): `drift`, `sync`, `alignment`,
/// `segments`, `reanchor`, `odometry_calibration`, `gyro`, `samples`, `heading_source`. Every figure
/// in report units (mm, deg, s); a figure the data cannot support is null and a `note` says why.
/// The caller adds `calibration`, `truth`, `timing` and `inputs` as it has them.
nlohmann::json EvaluationReportJson(const core::EvaluationResult& result, const core::EvaluationConfig& config);

/// Error against distance, one row per paired sample:
/// `t_s,s_m,error_mm,heading_error_deg,x_ref_mm,y_ref_mm,x_est_mm,y_est_mm` (for plots).
std::string FormatErrorCsv(const core::EvaluationResult& result);

/// Writes DIR/report.json (the given JSON, indented) and DIR/errors.csv, each atomically.
void WriteEvaluationOutputs(const std::string& dir, const nlohmann::json& report, const core::EvaluationResult& result);

/// Parses an --align value: initial | known-start | whole | none; throws InputError otherwise.
core::AlignmentMethod ParseAlignmentMethod(const std::string& text);

}  // namespace navcal::tools
