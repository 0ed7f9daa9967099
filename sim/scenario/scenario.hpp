#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/detection/marker_detector.hpp"
#include "core/detection/marker_tracker.hpp"
#include "sim/camera/camera_config.hpp"
#include "sim/robot/robot_config.hpp"
#include "sim/scenario/experiment_config.hpp"

namespace navcal::sim {

/// A whole simulated experiment as a scenario file describes it (scenarios/README.md).
/// Every section holds its defaults; the file states only what differs.
/// Figures of the published experiment a scenario reproduces, shown beside ours in its report.
struct PaperFigures {
  /// The paper's Table 3: validation RMS on its control points, mm, of the polynomial of order
  /// 1, 2, ... (scenarios/paper_2017.yaml: 8.178, 6.958, 18.273, 179.337); empty: no paper column.
  std::vector<double> control_rms_mm;
};

/// One robot of a group (`robots:`): its radio id and its own robot and drive, each the
/// top-level section with the entry's overrides merged over it.
struct RobotEntry {
  int id = 1;         ///< radio robot id, 0..999, unique in the scenario (= robot.telemetry.robot_id)
  RobotConfig robot;  ///< `robot:` with the entry's keys merged over it
  DriveConfig drive;  ///< `drive:` with the entry's `drive:` keys merged over it
};

/// How the robots' telemetry reaches the host (`radio_link:`).
enum class RadioLinkMode {
  kShared,    ///< one link for all (robots[0]'s radio settings): lines queue behind each other at one baud rate
  kPerRobot,  ///< each robot its own link with its own radio settings
};

struct Scenario {
  std::string name = "unnamed";  ///< shown in reports
  std::uint64_t seed = 1;        ///< master seed: every noise source derives its own stream from it
  RobotConfig robot;
  CameraConfig camera;
  SceneConfig scene;
  SensorConfig sensor;
  core::MarkerDetectorConfig detector;
  CalibrationProcedureConfig calibration;
  DriveConfig drive;
  /// Every robot, scenario order; at least one after loading. robots[0] mirrors `robot` and
  /// `drive` (which are robot 0's: every single-robot caller keeps working). Without `robots:` in
  /// the file, the one robot of `robot:` with id robot.telemetry.robot_id.
  std::vector<RobotEntry> robots;
  RadioLinkMode radio_link = RadioLinkMode::kPerRobot;  ///< `radio_link: shared | per_robot`
  /// The marker tracker (`tracker:`: max_markers, pair); max_markers defaults to the number of robots.
  core::MarkerTrackerConfig tracker;
  PaperFigures paper;  ///< only a scenario that reproduces a publication declares these
  /// `navcal run` keeps the recording's lossless video (as --keep-video; --no-keep-video overrides):
  /// for a short scenario whose video a hardware-path rehearsal replays (quick.yaml).
  bool keep_video = false;
};

/// The robots a session simulates, scenario order: robot 0 is `robot` and `drive` as they are now
/// (so code that edits them after loading is heard) with robots[0]'s id (or
/// robot.telemetry.robot_id when `robots` is empty: a Scenario built in code), then robots[1..].
std::vector<RobotEntry> SessionRobots(const Scenario& scenario);

/// Loads and checks a scenario file. Unknown keys, bad values and syntax errors are
/// core::InputError naming the file, line and key.
Scenario LoadScenario(const std::string& path);

/// The same checks on a scenario already parsed (a sweep's base with its axis values applied);
/// `file` names the source in error messages.
Scenario LoadScenario(const YAML::Node& root, const std::string& file);

}  // namespace navcal::sim
