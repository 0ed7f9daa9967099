#pragma once

#include <string>

#include "core/evaluation/evaluation.hpp"
#include "tools/report/run_report.hpp"

namespace navcal::tools {

/// Error against distance, one row per paired sample:
/// `t_s,s_m,error_mm,heading_error_deg,x_ref_mm,y_ref_mm,x_est_mm,y_est_mm` (for plots).
std::string FormatErrorCsv(const core::EvaluationResult& result);

/// Writes DIR/errors.csv, then DIR/report.json (`report`, indented), each atomically.
void WriteEvaluationOutputs(const std::string& dir, const RunReport& report, const core::EvaluationResult& result);

/// Writes DIR/report.json (`report`, indented) atomically. Writers call it last, so that a
/// report.json is there only when every other output of the run is.
void WriteReportJson(const std::string& dir, const RunReport& report);

/// Parses an --align value: initial | known-start | whole | none; throws InputError otherwise.
core::AlignmentMethod ParseAlignmentMethod(const std::string& text);

}  // namespace navcal::tools
