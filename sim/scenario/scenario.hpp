#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "core/detection/marker_detector.hpp"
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
  PaperFigures paper;  ///< only a scenario that reproduces a publication declares these
  /// `navcal run` keeps the recording's lossless video (as --keep-video; --no-keep-video overrides):
  /// for a short scenario whose video a hardware-path rehearsal replays (quick.yaml).
  bool keep_video = false;
};

/// Loads and checks a scenario file. Unknown keys, bad values and syntax errors are
/// core::InputError naming the file, line and key.
Scenario LoadScenario(const std::string& path);

/// The same checks on a scenario already parsed (a sweep's base with its axis values applied);
/// `file` names the source in error messages.
Scenario LoadScenario(const YAML::Node& root, const std::string& file);

}  // namespace navcal::sim
