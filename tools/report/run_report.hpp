#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>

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
  nlohmann::json other = nlohmann::json::object();  ///< top-level keys of other writers (the live loop's `live`)
};

/// The report of an evaluation alone (what `navcal evaluate --truth --estimate` writes); callers add the rest.
RunReport MakeRunReport(const core::EvaluationResult& result, const core::EvaluationConfig& config);

TelemetryReport MakeTelemetryReport(const core::TelemetryStats& stats);
CameraReport MakeCameraReport(const core::CameraTrack& track);

/// A figure for a command's summary line: `format` (fmt syntax, e.g. "{:.3f}") or "n/a" when null.
std::string FormatFigure(const std::optional<double>& value, const char* format);

void to_json(nlohmann::json& j, const RunReport& r);
void from_json(const nlohmann::json& j, RunReport& r);
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TruthReport, drift_rate_mm_per_m, max_error_mm, final_error_mm,
                                                heading_rate_deg_per_m, distance_m, time_offset_s, route_end_s,
                                                drift_rate_known_start_mm_per_m)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TimingReport, simulated_s, wall_s, frames)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(RadioReport, sent, lost, overflowed, corrupted, delivered)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(FieldReport, width_mm, height_mm)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(TelemetryReport, lines, samples, bad_lines, duplicates, bad_by_kind)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CameraReport, frames, detections, detection_rate, corrupt_frames,
                                                extrapolated, locks, losses, note, source)

}  // namespace navcal::tools
