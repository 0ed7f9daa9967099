#include "tools/pipeline/recording_evaluation.hpp"

#include <cmath>
#include <filesystem>

#include "core/base/atomic_file.hpp"
#include "core/base/error.hpp"
#include "core/evaluation/calibration_share.hpp"
#include "core/io/recording.hpp"
#include "core/trajectory/csv_format.hpp"
#include "core/trajectory/tum_format.hpp"
#include "tools/pipeline/meta_yaml.hpp"
#include "tools/report/evaluation_outputs.hpp"
#include "tools/report/report_html.hpp"

namespace navcal::tools {
namespace {

/// A trajectory file written through the core formats: without a heading the CSV's theta_rad is
/// empty and the TUM file carries navcal's no-heading comment, so nobody reads heading 0.
void WriteTrajectoryFiles(const std::string& stem, const core::PoseTrack& track) {
  core::WriteFileAtomic(stem + ".csv", core::FormatCsvTrajectory(track));
  core::WriteFileAtomic(stem + ".tum", core::FormatTum(track));
}

}  // namespace

core::OdometryParameters OdometryFromMeta(const std::string& meta_text) {
  core::OdometryParameters p;
  const YAML::Node meta = MetaMap(meta_text);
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
                                              const core::FloorModel& model, const core::EvaluationConfig& config) {
  RecordingEvaluation e;
  e.camera = std::move(camera);
  e.telemetry = std::move(telemetry);
  if (e.camera.track.size() < 2)
    throw core::InputError("the marker was seen in fewer than 2 frames: nothing to evaluate");
  if (e.telemetry.samples.empty()) throw core::InputError("no valid telemetry lines: nothing to evaluate");
  e.result = core::EvaluateRecording(e.camera.track, e.telemetry.samples, config);
  // No alignment, no drift: refuse rather than write figures and trajectories of nothing.
  if (!e.result.alignment) throw core::InputError(e.result.alignment_note);
  if (const auto share = core::CalibrationRateStd(e.camera, model, e.result, config))
    core::AddCalibrationUncertainty(e.result, *share);
  e.report = MakeRunReport(e.result, config);
  e.report.telemetry = MakeTelemetryReport(e.telemetry.stats);
  e.report.camera = MakeCameraReport(e.camera);
  AssociationReport single;
  single.method = "single";
  for (const auto& event : e.camera.events) {
    if (event.kind == core::TrackEvent::Kind::kLock) {
      single.track_ids.push_back(event.id);
      break;
    }
  }
  single.note = "one telemetry stream: the robot is the first track locked";
  e.report.robots = std::vector<RobotReport>{
      MakeRobotReport(e.telemetry.samples.front().sample.robot_id, e.report.evaluation, std::move(single))};
  return e;
}

CameraSource ParseCameraSource(const std::string& text) {
  if (text == "auto") return CameraSource::kAuto;
  if (text == "video") return CameraSource::kVideo;
  if (text == "detections") return CameraSource::kDetections;
  throw core::InputError("--camera-source: '" + text + "' is not auto, video or detections");
}

const char* CameraSourceName(CameraSource source) {
  return source == CameraSource::kDetections ? "detections" : "video";
}

double PairHeadingOffsetFromMeta(const std::string& meta_text) {
  for (const auto& entry : MetaMap(meta_text)) {
    double v = 0.0;
    if (entry.first.IsScalar() && entry.first.Scalar() == "pair_heading_offset_rad") {
      if (!entry.second.IsScalar() || !YAML::convert<double>::decode(entry.second, v) || !(std::abs(v) <= 7.0))
        throw core::InputError("meta.yaml: pair_heading_offset_rad: not an angle in radians");
      return v;
    }
  }
  return 0.0;
}

core::CameraTrack ReadRecordingCameraTrack(const core::RecordingReader& recording, const CalibrationFile& calibration,
                                           core::CameraTrackConfig track_config, CameraSource& source) {
  // Two-LED markers: where the second LED sits on the robot, as the capture's meta.yaml says.
  track_config.pair_heading_offset_rad = PairHeadingOffsetFromMeta(recording.meta_text());
  if (source == CameraSource::kAuto) source = recording.has_video() ? CameraSource::kVideo : CameraSource::kDetections;
  if (source == CameraSource::kVideo) {
    auto frames = recording.OpenFrames();
    return core::MeasureCameraTrack(*frames, calibration.model, calibration.hull_px, track_config);
  }
  // The markers as the capture's tracker found them; only the mapping to the floor is new.
  return core::ReplayCameraTrack(recording.ReadTracking(), calibration.model, calibration.hull_px,
                                 track_config.pair_heading_offset_rad);
}

RecordingEvaluation EvaluateRecordingDir(const std::string& dir, const CalibrationFile& calibration,
                                         const core::CameraTrackConfig& track_config, core::EvaluationConfig config,
                                         CameraSource source) {
  const core::RecordingReader recording(dir);
  config.nominal_odometry = OdometryFromMeta(recording.meta_text());
  core::CameraTrack camera = ReadRecordingCameraTrack(recording, calibration, track_config, source);
  try {
    RecordingEvaluation evaluation =
        EvaluateTrackAndTelemetry(std::move(camera), recording.ReadTelemetry(), calibration.model, config);
    evaluation.report.camera->source = CameraSourceName(source);
    return evaluation;
  } catch (const core::InputError& e) {
    throw core::InputError(dir + ": " + e.what());
  }
}

void WriteEvaluationDir(const std::string& dir, const RecordingEvaluation& e, const RunReport& report) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  // report.json comes last and only after everything else was written: a run that fails on the way
  // (a full disk, a plot that failed) or is killed leaves none, nor the one of an earlier run.
  const fs::path json = fs::path(dir) / "report.json";
  std::error_code ignored;
  fs::remove(json, ignored);
  WriteTrajectoryFiles(dir + "/trajectory_camera", core::ToPoseTrack(e.camera.track));
  core::PoseTrack odometry;
  odometry.has_orientation = true;
  for (std::size_t i = 0; i < e.result.paired_t_s.size(); ++i) {
    const auto& p = e.result.paired_estimate[i];
    odometry.poses.push_back(core::PlanarPose(e.result.paired_t_s[i], p.x_m, p.y_m, p.theta_rad));
  }
  WriteTrajectoryFiles(dir + "/trajectory_odometry", odometry);
  core::WriteFileAtomic(dir + "/errors.csv", FormatErrorCsv(e.result));
  WriteReportHtml(dir, report);  // its plots read errors.csv
  try {
    WriteReportJson(dir, report);
  } catch (const std::exception&) {
    fs::remove(fs::path(dir) / "report.html", ignored);  // no page of a report that is not there
    throw;
  }
}

void WriteEvaluationDir(const std::string& dir, const RecordingEvaluation& e, const nlohmann::json& report) {
  WriteEvaluationDir(dir, e, report.get<RunReport>());
}

}  // namespace navcal::tools
