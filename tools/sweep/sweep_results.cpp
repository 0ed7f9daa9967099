#include "tools/sweep/sweep_results.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "core/base/atomic_file.hpp"
#include "tools/sweep/sweep_job.hpp"
#include "tools/sweep/sweep_summary.hpp"

namespace navcal::tools {
namespace {

// One results.csv column of a job's metrics: its name (the metric's report key) and its cell.
struct Column {
  const char* key;
  std::string (*cell)(const SweepJobMetrics& m);
};

std::string CsvField(const std::string& text) {
  if (text.find_first_of(",\"\n\r") == std::string::npos) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}

// Fixed formatting so that a merge of cluster results and a local run give the same bytes.
std::string Cell(const std::optional<double>& v) { return v ? fmt::format("{:.4f}", *v) : ""; }
template <typename Integer>
std::string Cell(const std::optional<Integer>& v) {
  return v ? std::to_string(*v) : "";
}
std::string Cell(const std::optional<std::string>& v) { return v ? CsvField(*v) : ""; }

#define NAVCAL_METRIC_COLUMN(name)                               \
  Column {                                                       \
#name, [](const SweepJobMetrics& m) { return Cell(m.name); } \
  }
const Column kMetricColumns[] = {NAVCAL_METRIC_COLUMN(chosen_model),         NAVCAL_METRIC_COLUMN(chosen_order),
                                 NAVCAL_METRIC_COLUMN(control_rms_truth_mm), NAVCAL_METRIC_COLUMN(control_rms_mm),
                                 NAVCAL_METRIC_COLUMN(loo_rms_mm),           NAVCAL_METRIC_COLUMN(fit_rms_mm),
                                 NAVCAL_METRIC_COLUMN(reference_points),     NAVCAL_METRIC_COLUMN(control_points),
                                 NAVCAL_METRIC_COLUMN(missing_points),       NAVCAL_METRIC_COLUMN(frames),
                                 NAVCAL_METRIC_COLUMN(detection_rate),       NAVCAL_METRIC_COLUMN(false_markers)};
const Column kDriftColumns[] = {NAVCAL_METRIC_COLUMN(drift_rate_mm_per_m), NAVCAL_METRIC_COLUMN(drift_truth_mm_per_m),
                                NAVCAL_METRIC_COLUMN(drift_error_mm_per_m)};
#undef NAVCAL_METRIC_COLUMN

}  // namespace

std::optional<SweepJobResult> ReadJobResult(const std::string& out_dir, const SweepJob& job) {
  std::ifstream in(SweepJobFile(out_dir, job.id), std::ios::binary);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.is_object() || !j.contains("metrics")) return std::nullopt;
  try {
    SweepJobResult result = j.get<SweepJobResult>();
    if (result.id != job.id || result.index != job.index) return std::nullopt;
    return result;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;  // not a job result (or a damaged one): the job runs again
  }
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
  // One field after a comma (appended in two steps: "," + field trips GCC 12's -Wrestrict).
  const auto field = [&out](const std::string& text) {
    out += ',';
    out += text;
  };
  for (const SweepAxis& axis : spec.axes) field(CsvField(axis.path));
  field("status");
  for (const Column& c : kMetricColumns) field(c.key);
  if (drift) {
    for (const Column& c : kDriftColumns) field(c.key);
  }
  // A group's robots, by the ids of the first job's scenario (an axis changes entries, never adds
  // one): robot_ID_drift_rate_mm_per_m, robot_ID_drift_truth_mm_per_m, robot_ID_drift_error_mm_per_m.
  std::vector<int> robot_ids;
  if (drift && spec.JobCount() > 0) {
    const std::vector<sim::RobotEntry> robots = SweepJobScenario(spec, SweepJobAt(spec, 0)).robots;
    if (robots.size() > 1) {
      for (const auto& r : robots) robot_ids.push_back(r.id);
    }
  }
  for (const int id : robot_ids) {
    for (const char* key : {"drift_rate_mm_per_m", "drift_truth_mm_per_m", "drift_error_mm_per_m"})
      field(fmt::format("robot_{}_{}", id, key));
  }
  field("note");
  out += '\n';
  for (std::size_t i = 0; i < results.jobs.size(); ++i) {
    if (!results.jobs[i]) continue;
    const SweepJobResult& j = *results.jobs[i];
    const SweepJob job = SweepJobAt(spec, i);
    out += fmt::format("{},{},{},{}", job.index, job.id, job.replicate, job.seed);
    for (std::size_t a = 0; a < spec.axes.size(); ++a) field(CsvField(spec.axes[a].labels[job.value_index[a]]));
    field(CsvField(j.status));
    for (const Column& c : kMetricColumns) field(c.cell(j.metrics));
    if (drift) {
      for (const Column& c : kDriftColumns) field(c.cell(j.metrics));
    }
    for (const int id : robot_ids) {
      const auto r = std::find_if(j.metrics.robots.begin(), j.metrics.robots.end(),
                                  [id](const SweepRobotDrift& d) { return d.id == id; });
      const bool evaluated = r != j.metrics.robots.end();  // not: the robot was not evaluated in this job
      field(evaluated ? Cell(r->drift_rate_mm_per_m) : "");
      field(evaluated ? Cell(r->drift_truth_mm_per_m) : "");
      field(evaluated ? Cell(r->drift_error_mm_per_m) : "");
    }
    field(Cell(j.note));
    out += '\n';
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
