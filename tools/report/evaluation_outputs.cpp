#include "tools/report/evaluation_outputs.hpp"

#include <cstdio>
#include <filesystem>

#include "core/base/angles.hpp"
#include "core/base/atomic_file.hpp"
#include "core/base/error.hpp"

namespace navcal::tools {

core::AlignmentMethod ParseAlignmentMethod(const std::string& text) {
  if (text == "initial") return core::AlignmentMethod::kInitialSegment;
  if (text == "known-start") return core::AlignmentMethod::kKnownStart;
  if (text == "whole") return core::AlignmentMethod::kWholePath;
  if (text == "none") return core::AlignmentMethod::kNone;
  throw core::InputError("--align: '" + text + "' is not one of initial, known-start, whole, none");
}

std::string FormatErrorCsv(const core::EvaluationResult& r) {
  std::string out = "t_s,s_m,error_mm,heading_error_deg,x_ref_mm,y_ref_mm,x_est_mm,y_est_mm\n";
  char buf[256];
  const std::size_t n = std::min({r.drift.errors.size(), r.paired_reference.size(), r.paired_estimate.size()});
  for (std::size_t i = 0; i < n; ++i) {
    const auto& e = r.drift.errors[i];
    const auto& a = r.paired_reference[i];
    const auto& b = r.paired_estimate[i];
    std::snprintf(buf, sizeof buf, "%.6f,%.6f,%.4f,%.5f,%.4f,%.4f,%.4f,%.4f\n", e.t_s, e.s_m, e.error_m * 1000.0,
                  e.heading_error_rad * core::kDegPerRad, a.x_m * 1000.0, a.y_m * 1000.0, b.x_m * 1000.0,
                  b.y_m * 1000.0);
    out += buf;
  }
  return out;
}

void WriteEvaluationOutputs(const std::string& dir, const RunReport& report, const core::EvaluationResult& result) {
  core::WriteFileAtomic((std::filesystem::path(dir) / "errors.csv").string(), FormatErrorCsv(result));
  WriteReportJson(dir, report);
}

void WriteReportJson(const std::string& dir, const RunReport& report) {
  core::WriteFileAtomic((std::filesystem::path(dir) / "report.json").string(), nlohmann::json(report).dump(2) + "\n");
}

}  // namespace navcal::tools
