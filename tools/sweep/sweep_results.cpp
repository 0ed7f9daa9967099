#include "tools/sweep/sweep_results.hpp"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "core/base/atomic_file.hpp"
#include "tools/sweep/sweep_job.hpp"
#include "tools/sweep/sweep_summary.hpp"

namespace navcal::tools {
namespace {

struct Column {
  const char* key;
  const char* format;  // for numbers; integers are written as integers
};

const Column kMetricColumns[] = {{"chosen_model", ""},
                                 {"chosen_order", ""},
                                 {"control_rms_truth_mm", "{:.4f}"},
                                 {"control_rms_mm", "{:.4f}"},
                                 {"loo_rms_mm", "{:.4f}"},
                                 {"fit_rms_mm", "{:.4f}"},
                                 {"reference_points", ""},
                                 {"control_points", ""},
                                 {"missing_points", ""},
                                 {"frames", ""},
                                 {"detection_rate", "{:.4f}"},
                                 {"false_markers", ""}};
const Column kDriftColumns[] = {
    {"drift_rate_mm_per_m", "{:.4f}"}, {"drift_truth_mm_per_m", "{:.4f}"}, {"drift_error_mm_per_m", "{:.4f}"}};

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

std::string Cell(const nlohmann::json& value, const char* format) {
  if (value.is_null()) return "";
  if (value.is_string()) return CsvField(value.get<std::string>());
  if (value.is_boolean()) return value.get<bool>() ? "1" : "0";
  if (value.is_number_integer()) return std::to_string(value.get<std::int64_t>());
  if (value.is_number_unsigned()) return std::to_string(value.get<std::uint64_t>());
  if (value.is_number()) return fmt::format(fmt::runtime(*format ? format : "{:.6g}"), value.get<double>());
  return CsvField(value.dump());
}

}  // namespace

std::optional<nlohmann::json> ReadJobResult(const std::string& out_dir, const SweepJob& job) {
  std::ifstream in(SweepJobFile(out_dir, job.id), std::ios::binary);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || j.value("id", "") != job.id ||
      j.value("index", std::size_t{0} - 1) != job.index || !j.contains("metrics")) {
    return std::nullopt;
  }
  return j;
}

SweepResults ReadSweepResults(const SweepSpec& spec, const std::string& out_dir) {
  SweepResults results;
  results.jobs.resize(spec.JobCount());
  for (std::size_t i = 0; i < spec.JobCount(); ++i) {
    const SweepJob job = SweepJobAt(spec, i);
    results.jobs[i] = ReadJobResult(out_dir, job);
    if (!results.jobs[i]) results.missing_ids.push_back(job.id);
  }
  return results;
}

std::string ResultsCsv(const SweepSpec& spec, const SweepResults& results) {
  const bool drift = spec.metrics == SweepMetrics::kDrift;
  std::string out = "index,id,replicate,seed";
  for (const SweepAxis& axis : spec.axes) out += "," + CsvField(axis.path);
  out += ",status";
  for (const Column& c : kMetricColumns) out += std::string(",") + c.key;
  if (drift) {
    for (const Column& c : kDriftColumns) out += std::string(",") + c.key;
  }
  out += ",note\n";
  for (std::size_t i = 0; i < results.jobs.size(); ++i) {
    if (!results.jobs[i]) continue;
    const nlohmann::json& j = *results.jobs[i];
    const SweepJob job = SweepJobAt(spec, i);
    out += fmt::format("{},{},{},{}", job.index, job.id, job.replicate, job.seed);
    for (std::size_t a = 0; a < spec.axes.size(); ++a) out += "," + CsvField(spec.axes[a].labels[job.value_index[a]]);
    out += "," + Cell(j.value("status", nlohmann::json(nullptr)), "");
    const nlohmann::json& m = j["metrics"];
    for (const Column& c : kMetricColumns) out += "," + Cell(m.value(c.key, nlohmann::json(nullptr)), c.format);
    if (drift) {
      for (const Column& c : kDriftColumns) out += "," + Cell(m.value(c.key, nlohmann::json(nullptr)), c.format);
    }
    out += "," + Cell(j.value("note", nlohmann::json(nullptr)), "") + "\n";
  }
  return out;
}

SweepResults WriteSweepOutputs(const SweepSpec& spec, const std::string& out_dir) {
  SweepResults results = ReadSweepResults(spec, out_dir);
  core::WriteFileAtomic((std::filesystem::path(out_dir) / "results.csv").string(), ResultsCsv(spec, results));
  WriteSweepSummary(spec, results, out_dir);
  return results;
}

}  // namespace navcal::tools
