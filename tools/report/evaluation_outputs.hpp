#pragma once

#include <string>

#include "core/evaluation/evaluation.hpp"
#include "tools/report/run_report.hpp"

namespace navcal::tools {

/// Error against distance, one row per paired sample:
/// `t_s,s_m,error_mm,heading_error_deg,x_ref_mm,y_ref_mm,x_est_mm,y_est_mm` (for plots).
std::string FormatErrorCsv(const core::EvaluationResult& result);

/// Writes DIR/report.json (`report`, indented) and DIR/errors.csv, each atomically.
void WriteEvaluationOutputs(const std::string& dir, const RunReport& report, const core::EvaluationResult& result);

/// Parses an --align value: initial | known-start | whole | none; throws InputError otherwise.
core::AlignmentMethod ParseAlignmentMethod(const std::string& text);

}  // namespace navcal::tools
