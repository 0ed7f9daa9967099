#include "tools/pipeline/recording_evaluation.hpp"

#include <filesystem>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "core/base/atomic_file.hpp"
#include "core/base/error.hpp"
#include "core/io/recording.hpp"
#include "tools/report/evaluation_json.hpp"

namespace navcal::tools {
namespace {

nlohmann::json TelemetryJson(const core::TelemetryStats& s) {
  nlohmann::json j = {
      {"lines", s.lines}, {"samples", s.samples}, {"bad_lines", s.bad_lines}, {"duplicates", s.duplicates}};
  j["bad_by_kind"] = s.bad_by_kind;
  return j;
}

nlohmann::json CameraJson(const core::CameraTrack& c) {
  std::int64_t locks = 0, losses = 0;
  for (const auto& e : c.events) (e.kind == core::TrackEvent::Kind::kLock ? locks : losses)++;
  nlohmann::json j = {
      {"frames", c.frames},
      {"detections", c.points.size()},
      {"detection_rate", c.frames > 0 ? static_cast<double>(c.points.size()) / static_cast<double>(c.frames) : 0.0},
      {"corrupt_frames", c.corrupt_frames},
      {"extrapolated", c.extrapolated},
      {"locks", locks},
      {"losses", losses}};
  // Above 1 % of damaged frames the video itself is suspect (docs/reliability.md): say so.
  const std::int64_t all = c.frames + c.corrupt_frames;
  if (all > 0 && 100 * c.corrupt_frames > all) {
    j["note"] = std::to_string(c.corrupt_frames) + " of " + std::to_string(all) +
                " frames were damaged (undecodable or failing their pixel checksum) and were not measured";
  }
  return j;
}

std::string TrajectoryCsv(const std::vector<double>& t, const std::vector<core::Pose2>& poses) {
  std::ostringstream out;
  out.precision(10);
  out << "t_s,x_mm,y_mm,theta_rad\n";
  for (std::size_t i = 0; i < t.size(); ++i) {
    out << t[i] << "," << poses[i].x_m * 1000.0 << "," << poses[i].y_m * 1000.0 << "," << poses[i].theta_rad << "\n";
  }
  return out.str();
}

// TUM: t x y z qx qy qz qw, metres; a planar pose is a rotation about z.
std::string TrajectoryTum(const std::vector<double>& t, const std::vector<core::Pose2>& poses) {
  std::ostringstream out;
  out.precision(10);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double half = 0.5 * poses[i].theta_rad;
    out << t[i] << " " << poses[i].x_m << " " << poses[i].y_m << " 0 0 0 " << std::sin(half) << " " << std::cos(half)
        << "\n";
  }
  return out.str();
}

}  // namespace

core::OdometryParameters OdometryFromMeta(const std::string& meta_text) {
  core::OdometryParameters p;
  YAML::Node meta;
  try {
    meta = YAML::Load(meta_text);
  } catch (const YAML::Exception&) {
    return p;
  }
  if (!meta.IsMap()) return p;
  // A stated value beyond physical sense is bad input, never a nominal parameter.
  auto read = [&meta](const char* key, double& value, double max) {
    for (const auto& entry : meta) {
      double v = 0.0;
      if (entry.first.IsScalar() && entry.first.Scalar() == key && entry.second.IsScalar() &&
          YAML::convert<double>::decode(entry.second, v)) {
        if (!(v > 0.0 && v <= max))
          throw core::InputError("meta.yaml: " + std::string(key) + ": '" + entry.second.Scalar() + "' is not in (0, " +
                                 std::to_string(static_cast<long long>(max)) + "]");
        value = v;
      }
    }
  };
  read("odometry_left_radius_m", p.left_radius_m, 10.0);
  read("odometry_right_radius_m", p.right_radius_m, 10.0);
  read("odometry_track_m", p.track_m, 100.0);
  read("odometry_counts_per_rev", p.counts_per_rev, 1e9);
  return p;
}

RecordingEvaluation EvaluateTrackAndTelemetry(core::CameraTrack camera, core::TelemetryLog telemetry,
                                              const core::EvaluationConfig& config) {
  RecordingEvaluation e;
  e.camera = std::move(camera);
  e.telemetry = std::move(telemetry);
  if (e.camera.track.size() < 2)
    throw core::InputError("the marker was seen in fewer than 2 frames: nothing to evaluate");
  if (e.telemetry.samples.empty()) throw core::InputError("no valid telemetry lines: nothing to evaluate");
  e.result = core::EvaluateRecording(e.camera.track, e.telemetry.samples, config);
  // No alignment, no drift: refuse rather than write figures and trajectories of nothing.
  if (!e.result.alignment) throw core::InputError(e.result.alignment_note);
  e.report = EvaluationReportJson(e.result, config);
  e.report["telemetry"] = TelemetryJson(e.telemetry.stats);
  e.report["camera"] = CameraJson(e.camera);
  return e;
}

RecordingEvaluation EvaluateRecordingDir(const std::string& dir, const CalibrationFile& calibration,
                                         const core::CameraTrackConfig& track_config, core::EvaluationConfig config) {
  const core::RecordingReader recording(dir);
  config.nominal_odometry = OdometryFromMeta(recording.meta_text());
  auto frames = recording.OpenFrames();
  core::CameraTrack camera = core::MeasureCameraTrack(*frames, calibration.model, calibration.hull_px, track_config);
  try {
    return EvaluateTrackAndTelemetry(std::move(camera), recording.ReadTelemetry(), config);
  } catch (const core::InputError& e) {
    throw core::InputError(dir + ": " + e.what());
  }
}

void WriteEvaluationDir(const std::string& dir, const RecordingEvaluation& e, const nlohmann::json& report) {
  std::filesystem::create_directories(dir);
  std::vector<double> camera_t;
  std::vector<core::Pose2> camera_poses;
  for (const auto& p : e.camera.track.poses()) {
    camera_t.push_back(p.t_s);
    camera_poses.push_back(p.pose());
  }
  core::WriteFileAtomic(dir + "/trajectory_camera.csv", TrajectoryCsv(camera_t, camera_poses));
  core::WriteFileAtomic(dir + "/trajectory_camera.tum", TrajectoryTum(camera_t, camera_poses));
  core::WriteFileAtomic(dir + "/trajectory_odometry.csv", TrajectoryCsv(e.result.paired_t_s, e.result.paired_estimate));
  core::WriteFileAtomic(dir + "/trajectory_odometry.tum", TrajectoryTum(e.result.paired_t_s, e.result.paired_estimate));
  WriteEvaluationOutputs(dir, report, e.result);
}

}  // namespace navcal::tools
