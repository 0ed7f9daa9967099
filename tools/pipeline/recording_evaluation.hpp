#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "core/evaluation/camera_track.hpp"
#include "core/evaluation/evaluation.hpp"
#include "core/io/recording.hpp"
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

/// Where the evaluation of a recording takes the marker's pixels from.
enum class CameraSource {
  kAuto,        ///< the video when the recording has one, else its detections
  kVideo,       ///< the markers detected anew in video.mkv, with the given tracker settings
  kDetections,  ///< the tracker's output as recorded (detections.csv, track_events.csv): no re-detection
};

/// Parses `--camera-source`: auto, video or detections; InputError naming the flag otherwise.
CameraSource ParseCameraSource(const std::string& text);

/// "video" or "detections": report.json's `camera.source` (kAuto is never a source used).
const char* CameraSourceName(CameraSource source);

/// The camera track of a recording from its video (tracked anew with `track_config`) or its
/// detections, as `source` says (kAuto: the video when there is one); `source` is set to the one
/// used. The pair heading offset comes from the recording's meta.yaml.
core::CameraTrack ReadRecordingCameraTrack(const core::RecordingReader& recording, const CalibrationFile& calibration,
                                           core::CameraTrackConfig track_config, CameraSource& source);

/// The direction of a two-LED marker's second LED in the robot frame, radians, as a recording's
/// meta.yaml states it (`pair_heading_offset_rad`); 0 when it states none.
double PairHeadingOffsetFromMeta(const std::string& meta_text);

/// Reads a recording (real or simulated: the same code), takes the marker's pixels from its video
/// (tracked anew with `track_config`) or its detections as `source` says, maps them to the floor
/// with `calibration`, reads and checks its telemetry, and evaluates the odometry against the
/// camera track; `report.camera.source` says which was used. Throws InputError for a recording
/// that cannot be evaluated or lacks the source asked for.
RecordingEvaluation EvaluateRecordingDir(const std::string& recording_dir, const CalibrationFile& calibration,
                                         const core::CameraTrackConfig& track_config,
                                         core::EvaluationConfig evaluation_config,
                                         CameraSource source = CameraSource::kAuto);

/// The same analysis of an already measured camera track and telemetry (the live path).
/// `model` is the floor model the track was mapped with: its error's share of the drift
/// interval is added (core::CalibrationRateStd).
RecordingEvaluation EvaluateTrackAndTelemetry(core::CameraTrack camera, core::TelemetryLog telemetry,
                                              const core::FloorModel& model,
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
