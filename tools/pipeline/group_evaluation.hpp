#pragma once

#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/evaluation/camera_track.hpp"
#include "core/evaluation/evaluation.hpp"
#include "core/evaluation/robot_association.hpp"
#include "core/telemetry/telemetry_log.hpp"
#include "tools/pipeline/recording_evaluation.hpp"

namespace navcal::tools {

/// What navcal must know of a group's geometry to put each robot's LED where it is: the floor
/// model maps a pixel to the plane at the calibration height, and an LED at another height lies
/// on the same ray through the camera centre (docs/evaluation.md, "LED height").
struct GroupGeometry {
  std::optional<Eigen::Vector3d> camera_centre_m;  ///< floor frame, metres; none: no height correction
  double calibration_height_m = 0.15;              ///< LED height of the robot the floor was calibrated with
  std::map<int, double> led_height_m;  ///< robot id -> its LED height; a robot not listed: calibration height
};

/// One robot of a group: the tracks matched to it and its own evaluation.
struct RobotEvaluation {
  int robot_id = 0;
  core::RobotAssociation association;
  std::optional<RecordingEvaluation> evaluation;  ///< none: the robot could not be evaluated (`note` says why)
  std::string note;
};

/// The evaluation of every robot of a recording or a live run.
struct GroupEvaluation {
  core::AssociationResult association;
  std::vector<RobotEvaluation> robots;  ///< in the order of their robot ids
};

/// The robot's camera track from the tracklets matched to it: positions moved to the LED's own
/// height (when the geometry has a camera centre), joined in time (repeated times dropped).
core::CameraTrack RobotCameraTrack(const core::CameraTrack& all, const std::vector<int>& track_ids, double led_height_m,
                                   const GroupGeometry& geometry);

/// Splits the telemetry by robot id, matches the camera's tracks to the streams by their motion
/// (core::AssociateTracks), corrects each robot's LED height and evaluates each robot against its
/// own telemetry (EvaluateTrackAndTelemetry). A robot whose evaluation fails keeps its note; the
/// whole call throws InputError only when no robot could be evaluated.
GroupEvaluation EvaluateGroup(const core::CameraTrack& camera, const core::TelemetryLog& telemetry,
                              const core::FloorModel& model, const GroupGeometry& geometry,
                              const core::EvaluationConfig& config);

/// The number of robot ids in the telemetry's samples (a group when above 1).
std::size_t RobotIdCount(const core::TelemetryLog& telemetry);

/// The report of a group: the first evaluated robot's report at the top level (its keys as a
/// single robot's), `robots` with every robot, `camera` of the whole view.
RunReport MakeGroupReport(const GroupEvaluation& group, const core::CameraTrack& camera);

/// Writes each evaluated robot's files into DIR/robots/robot_ID/ (as WriteEvaluationDir), then
/// the first robot's files and `report` into DIR.
void WriteGroupDir(const std::string& dir, const GroupEvaluation& group, const RunReport& report);

/// A group recording's evaluation: the camera track of every marker, each robot's evaluation,
/// the report (MakeGroupReport with `camera.source`).
struct GroupRecordingEvaluation {
  core::CameraTrack camera;
  GroupEvaluation group;
  RunReport report;
};

/// EvaluateRecordingDir for a recording whose telemetry holds several robot ids; nullopt when it
/// holds one (then EvaluateRecordingDir is the analysis). The group's geometry comes from its
/// meta.yaml (GroupGeometryFromMeta); re-detection from the video follows as many markers as robots.
std::optional<GroupRecordingEvaluation> EvaluateGroupRecordingDir(const std::string& recording_dir,
                                                                  const CalibrationFile& calibration,
                                                                  core::CameraTrackConfig track_config,
                                                                  core::EvaluationConfig evaluation_config,
                                                                  CameraSource source = CameraSource::kAuto);

/// Reads a group geometry from a recording's meta.yaml text (keys camera_centre_mm "x,y,z",
/// calibration_led_height_m, led_height_m_ID); missing keys leave the defaults.
GroupGeometry GroupGeometryFromMeta(const std::string& meta_text);

}  // namespace navcal::tools
