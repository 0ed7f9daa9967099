#include "tools/report/run_report.hpp"

#include <algorithm>
#include <iterator>

#include <fmt/format.h>

namespace navcal::tools {
namespace {

// The top-level keys RunReport's own sections write (beside the evaluation's).
constexpr const char* kSectionKeys[] = {"telemetry", "camera", "inputs", "scenario_name", "seed",  "calibration",
                                        "field",     "truth",  "radio",  "timing",        "robots"};

template <typename T>
void Put(nlohmann::json& j, const char* key, const std::optional<T>& section) {
  if (section) j[key] = *section;
}

template <typename T>
void Take(const nlohmann::json& j, const char* key, std::optional<T>& section) {
  if (const auto it = j.find(key); it != j.end() && !it->is_null()) section = it->get<T>();
}

}  // namespace

RunReport MakeRunReport(const core::EvaluationResult& result, const core::EvaluationConfig& config) {
  RunReport r;
  r.evaluation = MakeEvaluationReport(result, config);
  return r;
}

RobotReport MakeRobotReport(int robot_id, const EvaluationReport& evaluation, AssociationReport association) {
  RobotReport r;
  r.robot_id = robot_id;
  if (!association.track_ids.empty()) r.track_id = association.track_ids.front();
  r.association = std::move(association);
  r.drift = evaluation.drift;
  r.heading_source = evaluation.heading_source;
  r.odometry_calibration = evaluation.odometry_calibration;
  r.gyro = evaluation.gyro;
  return r;
}

TelemetryReport MakeTelemetryReport(const core::TelemetryStats& s) {
  return {s.lines, s.samples, s.bad_lines, s.duplicates, s.bad_by_kind};
}

CameraReport MakeCameraReport(const core::CameraTrack& c) {
  CameraReport r;
  for (const auto& e : c.events) (e.kind == core::TrackEvent::Kind::kLock ? r.locks : r.losses)++;
  r.frames = c.frames;
  r.detections = c.points.size();
  r.detection_rate = c.frames > 0 ? static_cast<double>(c.points.size()) / static_cast<double>(c.frames) : 0.0;
  r.corrupt_frames = c.corrupt_frames;
  r.extrapolated = c.extrapolated;
  // Above 1 % of damaged frames the video itself is suspect (docs/reliability.md): say so.
  const std::int64_t all = c.frames + c.corrupt_frames;
  if (all > 0 && 100 * c.corrupt_frames > all) {
    r.note = std::to_string(c.corrupt_frames) + " of " + std::to_string(all) +
             " frames were damaged (undecodable or failing their pixel checksum) and were not measured";
  }
  return r;
}

std::string FormatFigure(const std::optional<double>& value, const char* format) {
  return value ? fmt::format(fmt::runtime(format), *value) : std::string("n/a");
}

void to_json(nlohmann::json& j, const RunReport& r) {
  j = r.evaluation;
  for (const auto& [key, value] : r.other.items()) j[key] = value;
  Put(j, "telemetry", r.telemetry);
  Put(j, "camera", r.camera);
  Put(j, "inputs", r.inputs);
  Put(j, "scenario_name", r.scenario_name);
  Put(j, "seed", r.seed);
  Put(j, "calibration", r.calibration);
  Put(j, "field", r.field);
  Put(j, "truth", r.truth);
  Put(j, "radio", r.radio);
  Put(j, "timing", r.timing);
  Put(j, "robots", r.robots);
}

void from_json(const nlohmann::json& j, RunReport& r) {
  r = RunReport{};
  r.evaluation = j.get<EvaluationReport>();
  Take(j, "telemetry", r.telemetry);
  Take(j, "camera", r.camera);
  Take(j, "inputs", r.inputs);
  Take(j, "scenario_name", r.scenario_name);
  Take(j, "seed", r.seed);
  Take(j, "calibration", r.calibration);
  Take(j, "field", r.field);
  Take(j, "truth", r.truth);
  Take(j, "radio", r.radio);
  Take(j, "timing", r.timing);
  Take(j, "robots", r.robots);
  const nlohmann::json evaluation_keys = EvaluationReport{};
  for (const auto& [key, value] : j.items()) {
    const bool known = evaluation_keys.contains(key) ||
                       std::find(std::begin(kSectionKeys), std::end(kSectionKeys), key) != std::end(kSectionKeys);
    if (!known) r.other[key] = value;
  }
}

}  // namespace navcal::tools
