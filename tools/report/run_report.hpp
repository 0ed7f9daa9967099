#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/evaluation/camera_track.hpp"
#include "core/telemetry/telemetry_log.hpp"
#include "tools/report/calibration_report.hpp"
#include "tools/report/evaluation_report.hpp"
#include "tools/report/report_json.hpp"

namespace navcal::tools {

/// `truth` (a simulation only): the odometry's drift from exact poses, never from the camera path.
struct TruthReport {
  std::optional<double> drift_rate_mm_per_m;     ///< exact drift slope, mm per metre
  std::optional<double> max_error_mm;            ///< largest exact position error, mm
  std::optional<double> final_error_mm;          ///< exact position error at the end, mm
  std::optional<double> heading_rate_deg_per_m;  ///< exact heading drift slope, deg per metre
  double distance_m = 0.0;                       ///< true path length of the drive, metres
  std::optional<double> time_offset_s;           ///< the offset the evaluation should find, seconds
  double route_end_s = 0.0;                      ///< host time at which the route ended, seconds
  /// The same drift slope with the odometry placed at the exact start pose instead of by the
  /// evaluation's alignment: the robot's own drift, which the initial-segment fit under-reads by
  /// the drift of the fitted first metres (on short drives by tens of per cent), mm per metre.
  std::optional<double> drift_rate_known_start_mm_per_m;
  /// RMS distance between the camera-measured and the true LED position (at the LED's own height)
  /// over the frames of the drive in which the robot was tracked, mm.
  std::optional<double> camera_rms_mm;
};

/// `robots[].association`: how a robot's camera track was told from the others.
struct AssociationReport {
  std::string method;                ///< "motion" (tracks matched to telemetry by their motion), "single"
  std::optional<double> confidence;  ///< posterior of the chosen match, 0..1 (docs/evaluation.md)
  std::vector<int> track_ids;        ///< the tracker ids joined into the robot's track
  std::optional<std::string> note;
};

/// `robots[].truth` (a simulation only): exact figures of one robot.
struct RobotTruthReport {
  std::optional<double> drift_rate_mm_per_m;     ///< as truth.drift_rate_mm_per_m
  std::optional<double> max_error_mm;            ///< as truth.max_error_mm
  std::optional<double> heading_rate_deg_per_m;  ///< as truth.heading_rate_deg_per_m
  std::optional<double> camera_rms_mm;           ///< as truth.camera_rms_mm
  std::optional<double> led_height_mm;           ///< the robot's LED above the floor, mm
  double distance_m = 0.0;                       ///< true path length of its drive, metres
};

/// `robots[]`: one robot of the run, against its own telemetry.
struct RobotReport {
  int robot_id = 0;
  std::optional<int> track_id;  ///< the first tracker id of its camera track
  AssociationReport association;
  DriftReport drift;
  std::string heading_source;
  OdometryCalibrationReport odometry_calibration;
  GyroReport gyro;
  std::optional<RobotTruthReport> truth;
  std::optional<std::string> note;  ///< why the robot could not be evaluated
};

/// `timing`: what a run cost.
struct TimingReport {
  double simulated_s = 0.0;
  double wall_s = 0.0;
  std::int64_t frames = 0;
};

/// `radio` (a simulation only): the simulated link's counts.
struct RadioReport {
  std::uint64_t sent = 0;
  std::uint64_t lost = 0;
  std::uint64_t overflowed = 0;
  std::uint64_t corrupted = 0;
  std::uint64_t delivered = 0;
};

/// `field`: the floor area the camera sees, mm (for the trajectory plot).
struct FieldReport {
  double width_mm = 0.0;
  double height_mm = 0.0;
};

/// `telemetry` (a recording): line counts of the telemetry log.
struct TelemetryReport {
  std::int64_t lines = 0;
  std::int64_t samples = 0;
  std::int64_t bad_lines = 0;
  std::int64_t duplicates = 0;
  std::map<std::string, std::int64_t> bad_by_kind;
};

/// `camera` (a recording): how well the marker was tracked.
struct CameraReport {
  std::int64_t frames = 0;
  std::size_t detections = 0;
  double detection_rate = 0.0;  ///< detections per frame
  std::int64_t corrupt_frames = 0;
  std::int64_t extrapolated = 0;
  std::int64_t locks = 0;
  std::int64_t losses = 0;
  std::optional<std::string> note;  ///< above 1 % damaged frames: how many could not be trusted
  /// Where the markers came from: "video" (detected anew in a recording's video), "detections" (a
  /// recording's detections.csv, as detected when it was recorded) or "live" (detected in the
  /// frames as they came: `run`, `track`).
  std::optional<std::string> source;
};

/// report.json of `navcal run`, `navcal evaluate` and `navcal track`: the evaluation's keys at the
/// top level, then the sections each command has (absent, not null, when it has none).
struct RunReport {
  EvaluationReport evaluation;
  std::optional<TelemetryReport> telemetry;
  std::optional<CameraReport> camera;
  std::optional<std::map<std::string, std::string>> inputs;  ///< the files evaluated
  std::optional<std::string> scenario_name;
  std::optional<std::uint64_t> seed;
  std::optional<CalibrationReport> calibration;
  std::optional<FieldReport> field;
  std::optional<TruthReport> truth;
  std::optional<RadioReport> radio;
  std::optional<TimingReport> timing;
  /// Every robot of the run, each against its own telemetry; one entry for a single robot (the
  /// top-level keys are that robot's; with several, the first robot's).
  std::optional<std::vector<RobotReport>> robots;
  nlohmann::json other = nlohmann::json::object();  ///< top-level keys of other writers (the live loop's `live`)
};

/// The report of an evaluation alone (what `navcal evaluate --truth --estimate` writes); callers add the rest.
RunReport MakeRunReport(const core::EvaluationResult& result, const core::EvaluationConfig& config);

/// One robot's entry of `robots` from the report of its own evaluation (its drift, heading,
/// odometry calibration and gyro, as the top-level keys of a single robot's report).
RobotReport MakeRobotReport(int robot_id, const EvaluationReport& evaluation, AssociationReport association);

TelemetryReport MakeTelemetryReport(const core::TelemetryStats& stats);
CameraReport MakeCameraReport(const core::CameraTrack& track);

/// A figure for a command's summary line: `format` (fmt syntax, e.g. "{:.3f}") or "n/a" when null.
std::string FormatFigure(const std::optional<double>& value, const char* format);

void to_json(nlohmann::json& j, const RunReport& r);
void from_json(const nlohmann::json& j, RunReport& r);
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TruthReport, drift_rate_mm_per_m, max_error_mm, final_error_mm,
                                                heading_rate_deg_per_m, distance_m, time_offset_s, route_end_s,
                                                drift_rate_known_start_mm_per_m, camera_rms_mm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(AssociationReport, method, confidence, track_ids, note)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RobotTruthReport, drift_rate_mm_per_m, max_error_mm,
                                                heading_rate_deg_per_m, camera_rms_mm, led_height_mm, distance_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RobotReport, robot_id, track_id, association, drift, heading_source,
                                                odometry_calibration, gyro, truth, note)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TimingReport, simulated_s, wall_s, frames)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RadioReport, sent, lost, overflowed, corrupted, delivered)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FieldReport, width_mm, height_mm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TelemetryReport, lines, samples, bad_lines, duplicates, bad_by_kind)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CameraReport, frames, detections, detection_rate, corrupt_frames,
                                                extrapolated, locks, losses, note, source)

}  // namespace navcal::tools
