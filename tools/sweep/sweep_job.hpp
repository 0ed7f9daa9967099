#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "tools/sweep/sweep_spec.hpp"

namespace navcal::tools {

/// DIR/jobs/ID.json: where a job's result goes.
std::string SweepJobFile(const std::string& out_dir, const std::string& id);

/// Runs one job of the sweep and returns its result: {id, index, replicate, seed, axes: {path:
/// label}, status: "ok" | "failed", note, metrics: {chosen_model, chosen_order,
/// control_rms_truth_mm, control_rms_mm, loo_rms_mm, fit_rms_mm, reference_points,
/// control_points, missing_points, frames, detection_rate, false_markers, and with drift metrics
/// drift_rate_mm_per_m, drift_truth_mm_per_m, drift_error_mm_per_m}, timing: {wall_s,
/// simulated_s}}. A scenario whose calibration cannot be fitted (the LED was not found often
/// enough) is a result too: status "failed", the reason in `note`, the fit's figures null.
/// Drift jobs work in DIR/work/ID/ and remove it when done.
nlohmann::json RunSweepJob(const SweepSpec& spec, const SweepJob& job, const std::string& out_dir);

}  // namespace navcal::tools
