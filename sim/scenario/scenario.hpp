#pragma once

#include <cstdint>
#include <string>

#include <yaml-cpp/yaml.h>

#include "core/detection/marker_detector.hpp"
#include "sim/camera/camera_config.hpp"
#include "sim/robot/robot_config.hpp"
#include "sim/scenario/experiment_config.hpp"

namespace navcal::sim {

/// A whole simulated experiment as a scenario file describes it (scenarios/README.md).
/// Every section holds its defaults; the file states only what differs.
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
};

/// Loads and checks a scenario file. Unknown keys, bad values and syntax errors are
/// core::InputError naming the file, line and key.
Scenario LoadScenario(const std::string& path);

/// The same checks on a scenario already parsed (a sweep's base with its axis values applied);
/// `file` names the source in error messages.
Scenario LoadScenario(const YAML::Node& root, const std::string& file);

}  // namespace navcal::sim
