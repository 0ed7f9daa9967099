#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/evaluation/camera_track.hpp"
#include "core/evaluation/evaluation.hpp"
#include "core/telemetry/telemetry_log.hpp"
#include "tools/io/calibration_file.hpp"
#include "tools/report/run_report.hpp"

namespace navcal::tools {

/// The whole analysis of one recording directory: camera track, telemetry, evaluation.
struct RecordingEvaluation {
  core::CameraTrack camera;
  core::TelemetryLog telemetry;
  core::EvaluationResult result;
  RunReport report;  ///< report.json: the evaluation, `telemetry` and `camera` (callers add the rest)
};

/// The nominal odometry parameters a recording's meta.yaml states (odometry_* keys), or the
/// defaults when it states none. A stated value that is not a positive number of sense (radii
/// up to 10 m, track up to 100 m, counts up to 1e9 a turn) is an InputError naming meta.yaml.
core::OdometryParameters OdometryFromMeta(const std::string& meta_text);

/// Reads a recording (real or simulated: the same code), tracks the marker in its video, maps it
/// to the floor with `calibration`, reads and checks its telemetry, and evaluates the odometry
/// against the camera track. Throws InputError for a recording that cannot be evaluated.
RecordingEvaluation EvaluateRecordingDir(const std::string& recording_dir, const CalibrationFile& calibration,
                                         const core::CameraTrackConfig& track_config,
                                         core::EvaluationConfig evaluation_config);

/// The same analysis of an already measured camera track and telemetry (the live path).
RecordingEvaluation EvaluateTrackAndTelemetry(core::CameraTrack camera, core::TelemetryLog telemetry,
                                              const core::EvaluationConfig& evaluation_config);

/// Writes the camera and odometry trajectories as CSV (t_s,x_mm,y_mm[,theta_rad]) and TUM
/// (trajectory_camera.*, trajectory_odometry.*), DIR/errors.csv, DIR/report.html with its plots and,
/// last, DIR/report.json: a failure on the way leaves no report.json (an earlier one is removed
/// first), and a report.json that cannot be written takes report.html with it.
void WriteEvaluationDir(const std::string& dir, const RecordingEvaluation& evaluation, const RunReport& report);

/// The same for a report already turned into JSON (the live loop, until it builds a RunReport):
/// read back into a RunReport, so that report.json is written by the one writer.
void WriteEvaluationDir(const std::string& dir, const RecordingEvaluation& evaluation, const nlohmann::json& report);

}  // namespace navcal::tools
