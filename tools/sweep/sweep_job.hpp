#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/report/report_json.hpp"
#include "tools/sweep/sweep_spec.hpp"

namespace navcal::tools {

/// The figures of one job (results.csv's columns); null where the job could not measure them.
/// One robot of a group in a drift sweep (report.json `robots[]`): its drift and the exact one.
struct SweepRobotDrift {
  int id = 0;                                  ///< the robot's radio id
  std::optional<double> drift_rate_mm_per_m;   ///< camera-measured drift
  std::optional<double> drift_truth_mm_per_m;  ///< exact drift
  std::optional<double> drift_error_mm_per_m;  ///< camera - exact
};

struct SweepJobMetrics {
  std::optional<std::string> chosen_model;      ///< "poly" or "radial"
  std::optional<int> chosen_order;              ///< null for the radial model
  std::optional<double> control_rms_truth_mm;   ///< chosen model on the control points vs exact positions
  std::optional<double> control_rms_mm;         ///< the same vs the measured positions
  std::optional<double> loo_rms_mm;             ///< leave-one-out RMS of the chosen model
  std::optional<double> fit_rms_mm;             ///< fit RMS of the chosen model
  std::optional<std::size_t> reference_points;  ///< reference points with a detection
  std::optional<std::size_t> control_points;    ///< control points with a detection
  std::optional<std::size_t> missing_points;    ///< points without a detection
  std::optional<std::int64_t> frames;           ///< frames of the calibration procedure
  std::optional<double> detection_rate;         ///< share of those frames in which the LED was found
  std::optional<std::int64_t> false_markers;    ///< detections that were not the LED
  std::optional<double> drift_rate_mm_per_m;    ///< drift sweeps: camera-measured drift
  std::optional<double> drift_truth_mm_per_m;   ///< drift sweeps: exact drift
  std::optional<double> drift_error_mm_per_m;   ///< drift sweeps: camera - exact
  /// Drift sweeps of a group (more than one robot): every evaluated robot, by id; the drift_*
  /// above are the first robot's, as report.json's top-level keys are.
  std::vector<SweepRobotDrift> robots;
};

/// What a job cost.
struct SweepJobTiming {
  double wall_s = 0.0;
  std::optional<double> simulated_s;
};

/// DIR/jobs/ID.json: one job's result.
struct SweepJobResult {
  std::string id;
  std::size_t index = 0;
  int replicate = 0;
  std::uint64_t seed = 0;
  std::map<std::string, std::string> axes;  ///< axis path -> the value's label
  std::string status = "ok";                ///< "ok" or "failed"
  std::optional<std::string> note;          ///< why it failed
  SweepJobMetrics metrics;
  SweepJobTiming timing;
};

/// DIR/jobs/ID.json: where a job's result goes.
std::string SweepJobFile(const std::string& out_dir, const std::string& id);

/// Runs one job of the sweep and returns its result. A scenario whose calibration cannot be
/// fitted (the LED was not found often enough) is a result too: status "failed", the reason in
/// `note`, the fit's figures null. Drift jobs work in DIR/work/ID/ and remove it when done.
SweepJobResult RunSweepJob(const SweepSpec& spec, const SweepJob& job, const std::string& out_dir);

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SweepRobotDrift, id, drift_rate_mm_per_m, drift_truth_mm_per_m,
                                                drift_error_mm_per_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SweepJobMetrics, chosen_model, chosen_order, control_rms_truth_mm,
                                                control_rms_mm, loo_rms_mm, fit_rms_mm, reference_points,
                                                control_points, missing_points, frames, detection_rate, false_markers,
                                                drift_rate_mm_per_m, drift_truth_mm_per_m, drift_error_mm_per_m, robots)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SweepJobTiming, wall_s, simulated_s)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(SweepJobResult, id, index, replicate, seed, axes, status, note, metrics,
                                                timing)

}  // namespace navcal::tools
