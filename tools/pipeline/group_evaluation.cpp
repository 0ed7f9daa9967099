#include "tools/pipeline/group_evaluation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "core/base/error.hpp"
#include "core/evaluation/led_height.hpp"
#include "tools/pipeline/meta_yaml.hpp"

namespace navcal::tools {

core::CameraTrack RobotCameraTrack(const core::CameraTrack& all, const std::vector<int>& track_ids, double led_height_m,
                                   const GroupGeometry& geometry) {
  const auto corrected = [&](const Eigen::Vector2d& p) {
    if (!geometry.camera_centre_m) return p;
    return core::CorrectLedHeight(p, led_height_m, geometry.calibration_height_m, *geometry.camera_centre_m);
  };
  core::CameraTrack robot;
  robot.frames = all.frames;
  robot.corrupt_frames = all.corrupt_frames;
  std::vector<core::TimedPose> poses;
  bool heading = !track_ids.empty();
  for (const core::Tracklet& t : all.tracklets) {
    if (std::find(track_ids.begin(), track_ids.end(), t.track_id) == track_ids.end()) continue;
    heading = heading && t.track.has_heading();
    for (core::TrackPoint p : t.points) {
      p.point_in_floor_m = corrected(p.point_in_floor_m);
      robot.extrapolated += p.extrapolated ? 1 : 0;
      robot.points.push_back(p);
    }
    for (core::TimedPose pose : t.track.poses()) {
      const Eigen::Vector2d at = corrected(pose.position());
      pose.x_m = at.x();
      pose.y_m = at.y();
      poses.push_back(pose);
    }
  }
  for (const auto& e : all.events)
    if (std::find(track_ids.begin(), track_ids.end(), e.id) != track_ids.end()) robot.events.push_back(e);
  // Tracklets of one robot follow each other in time; a frame seen by two (a re-acquisition in
  // the frame of a loss) keeps the first.
  const auto by_time = [](const auto& a, const auto& b) { return a.t_s < b.t_s; };
  std::stable_sort(robot.points.begin(), robot.points.end(), by_time);
  std::stable_sort(poses.begin(), poses.end(), by_time);
  std::vector<core::TimedPose> increasing;
  for (const auto& pose : poses)
    if (increasing.empty() || pose.t_s > increasing.back().t_s) increasing.push_back(pose);
  robot.track = core::Trajectory(std::move(increasing), heading);
  return robot;
}

std::size_t RobotIdCount(const core::TelemetryLog& telemetry) {
  std::set<int> ids;
  for (const auto& s : telemetry.samples) ids.insert(s.sample.robot_id);
  return ids.size();
}

GroupEvaluation EvaluateGroup(const core::CameraTrack& camera, const core::TelemetryLog& telemetry,
                              const core::FloorModel& model, const GroupGeometry& geometry,
                              const core::EvaluationConfig& config) {
  GroupEvaluation group;
  const std::vector<core::TelemetryStream> streams = core::SplitByRobot(telemetry.samples);
  group.association = core::AssociateTracks(camera.tracklets, streams);
  std::string failures;
  for (const core::TelemetryStream& stream : streams) {
    RobotEvaluation robot;
    robot.robot_id = stream.robot_id;
    const auto matched = std::find_if(group.association.robots.begin(), group.association.robots.end(),
                                      [&](const core::RobotAssociation& a) { return a.robot_id == stream.robot_id; });
    if (matched == group.association.robots.end() || matched->track_ids.empty()) {
      robot.note = "no camera track was matched to this robot's telemetry";
    } else {
      robot.association = *matched;
      const auto height = geometry.led_height_m.find(stream.robot_id);
      core::CameraTrack track = RobotCameraTrack(
          camera, matched->track_ids,
          height == geometry.led_height_m.end() ? geometry.calibration_height_m : height->second, geometry);
      core::TelemetryLog own;
      own.stats = telemetry.stats;  // the log's counts, all robots: the lines share one log
      own.samples = stream.records;
      try {
        robot.evaluation = EvaluateTrackAndTelemetry(std::move(track), std::move(own), model, config);
      } catch (const core::InputError& e) {
        robot.note = e.what();
      }
    }
    if (!robot.evaluation)
      failures += (failures.empty() ? "" : "; ") + std::to_string(robot.robot_id) + ": " + robot.note;
    group.robots.push_back(std::move(robot));
  }
  std::sort(group.robots.begin(), group.robots.end(),
            [](const RobotEvaluation& a, const RobotEvaluation& b) { return a.robot_id < b.robot_id; });
  const bool any = std::any_of(group.robots.begin(), group.robots.end(),
                               [](const RobotEvaluation& r) { return r.evaluation.has_value(); });
  if (!any) throw core::InputError("no robot of the group could be evaluated (" + failures + ")");
  return group;
}

RunReport MakeGroupReport(const GroupEvaluation& group, const core::CameraTrack& camera) {
  std::optional<RunReport> first;  // the first evaluated robot's keys go to the top level
  std::vector<RobotReport> robots;
  for (const RobotEvaluation& r : group.robots) {
    AssociationReport association;
    association.method = group.association.method;
    association.track_ids = r.association.track_ids;
    if (r.evaluation) {
      association.confidence = Finite(r.association.confidence);
      robots.push_back(MakeRobotReport(r.robot_id, r.evaluation->report.evaluation, association));
      if (!first) first = r.evaluation->report;
    } else {
      RobotReport row;
      row.robot_id = r.robot_id;
      row.association = association;
      row.note = r.note;
      robots.push_back(row);
    }
  }
  RunReport report = first ? *first : RunReport{};
  report.robots = std::move(robots);
  report.camera = MakeCameraReport(camera);
  return report;
}

void WriteGroupDir(const std::string& dir, const GroupEvaluation& group, const RunReport& report) {
  const RobotEvaluation* first = nullptr;
  for (const RobotEvaluation& r : group.robots) {
    if (!r.evaluation) continue;
    if (!first) first = &r;
    RunReport own = r.evaluation->report;
    own.scenario_name = report.scenario_name;
    own.field = report.field;
    if (report.robots)
      for (const RobotReport& row : *report.robots)
        if (row.robot_id == r.robot_id) {
          own.robots = std::vector<RobotReport>{row};
          if (row.truth) {
            // The robot's exact figures where a single robot's report has them.
            TruthReport truth;
            truth.drift_rate_mm_per_m = row.truth->drift_rate_mm_per_m;
            truth.max_error_mm = row.truth->max_error_mm;
            truth.heading_rate_deg_per_m = row.truth->heading_rate_deg_per_m;
            truth.camera_rms_mm = row.truth->camera_rms_mm;
            truth.distance_m = row.truth->distance_m;
            own.truth = truth;
          }
        }
    WriteEvaluationDir(dir + "/robots/robot_" + std::to_string(r.robot_id), *r.evaluation, own);
  }
  if (!first) throw core::InputError("no robot of the group was evaluated: nothing to write");
  WriteEvaluationDir(dir, *first->evaluation, report);
}

std::optional<GroupRecordingEvaluation> EvaluateGroupRecordingDir(const std::string& dir,
                                                                  const CalibrationFile& calibration,
                                                                  core::CameraTrackConfig track_config,
                                                                  core::EvaluationConfig config, CameraSource source) {
  const core::RecordingReader recording(dir);
  const core::TelemetryLog telemetry = recording.ReadTelemetry();
  const std::size_t robots = RobotIdCount(telemetry);
  if (robots < 2) return std::nullopt;
  config.nominal_odometry = OdometryFromMeta(recording.meta_text());
  const GroupGeometry geometry = GroupGeometryFromMeta(recording.meta_text());
  track_config.tracker.max_markers = std::max(track_config.tracker.max_markers, static_cast<int>(robots));
  GroupRecordingEvaluation e;
  e.camera = ReadRecordingCameraTrack(recording, calibration, track_config, source);
  try {
    e.group = EvaluateGroup(e.camera, telemetry, calibration.model, geometry, config);
  } catch (const core::InputError& error) {
    throw core::InputError(dir + ": " + error.what());
  }
  e.report = MakeGroupReport(e.group, e.camera);
  e.report.camera->source = CameraSourceName(source);
  return e;
}

GroupGeometry GroupGeometryFromMeta(const std::string& meta_text) {
  GroupGeometry g;
  const YAML::Node meta = MetaMap(meta_text);
  const auto number = [](const YAML::Node& node, const std::string& key) {
    double v = 0.0;
    if (!node.IsScalar() || !YAML::convert<double>::decode(node, v) || !std::isfinite(v) || v < 0.0 || v > 100.0)
      throw core::InputError("meta.yaml: " + key + ": '" + (node.IsScalar() ? node.Scalar() : std::string("?")) +
                             "' is not a height in metres (0..100)");
    return v;
  };
  for (const auto& entry : meta) {
    if (!entry.first.IsScalar()) continue;
    const std::string key = entry.first.Scalar();
    if (key == "calibration_led_height_m") {
      g.calibration_height_m = number(entry.second, key);
    } else if (key.rfind("led_height_m_", 0) == 0) {
      int id = -1;
      try {
        id = std::stoi(key.substr(13));
      } catch (const std::exception&) {
        throw core::InputError("meta.yaml: " + key + ": the robot id after led_height_m_ is not a number");
      }
      g.led_height_m[id] = number(entry.second, key);
    } else if (key == "camera_centre_mm" && entry.second.IsScalar()) {
      std::istringstream in(entry.second.Scalar());
      Eigen::Vector3d c;
      char comma = 0;
      if (!(in >> c.x() >> comma >> c.y() >> comma >> c.z()) || !c.allFinite() || std::abs(c.x()) > 1e6 ||
          std::abs(c.y()) > 1e6 || c.z() <= 0.0 || c.z() > 1e6)
        throw core::InputError("meta.yaml: camera_centre_mm: '" + entry.second.Scalar() +
                               "' is not x,y,z in mm with z above the floor");
      g.camera_centre_m = c / 1000.0;
    }
  }
  return g;
}

}  // namespace navcal::tools
