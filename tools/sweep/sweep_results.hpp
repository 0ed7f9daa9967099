#pragma once

#include <optional>
#include <string>
#include <vector>

#include "tools/sweep/sweep_job.hpp"
#include "tools/sweep/sweep_spec.hpp"

namespace navcal::tools {

/// The finished jobs of a sweep's output folder.
struct SweepResults {
  std::vector<std::optional<SweepJobResult>> jobs;  ///< by job index; empty where the job has not finished
  std::vector<std::string> missing_ids;             ///< ids of the jobs without a result, in index order
};

/// The result of job `job` in DIR/jobs/, if it is there and belongs to it (its id and index match).
std::optional<SweepJobResult> ReadJobResult(const std::string& out_dir, const SweepJob& job);

/// Every job's result that DIR/jobs/ holds.
SweepResults ReadSweepResults(const SweepSpec& spec, const std::string& out_dir);

/// results.csv: one row per finished job in index order, the axes' values as written, fixed
/// number formatting and no wall-clock figures, so that a merge of cluster results and a local
/// run give the same bytes. Columns: index, id, replicate, seed, one per axis (its path), status,
/// chosen_model, chosen_order, control_rms_truth_mm, control_rms_mm, loo_rms_mm, fit_rms_mm,
/// reference_points, control_points, missing_points, frames, detection_rate, false_markers,
/// drift_rate_mm_per_m, drift_truth_mm_per_m, drift_error_mm_per_m (drift sweeps only; a group's
/// first robot), robot_ID_drift_rate_mm_per_m, robot_ID_drift_truth_mm_per_m,
/// robot_ID_drift_error_mm_per_m for each robot of a group's base scenario (drift sweeps of a
/// group only), note.
std::string ResultsCsv(const SweepSpec& spec, const SweepResults& results);

/// Writes DIR/results.csv and DIR/summary.html (plots in DIR/plots/) from what DIR/jobs/ holds;
/// returns what it read.
SweepResults WriteSweepOutputs(const SweepSpec& spec, const std::string& out_dir);

}  // namespace navcal::tools
