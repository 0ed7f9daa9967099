#pragma once

#include "core/detection/marker_detector.hpp"
#include "core/detection/marker_tracker.hpp"
#include "sim/camera/camera_config.hpp"
#include "sim/robot/robot_config.hpp"
#include "sim/scenario/config_reader.hpp"
#include "sim/scenario/experiment_config.hpp"

namespace navcal::sim {

/// Readers of the scenario file's sections: each reads its section's fields (the XxxFields list
/// beside the config struct, with the ranges defined there) plus the forms only a file has
/// (`tilt_deg`, `glare_level`, `grid`, `order: auto`, `threshold: auto`). Fields absent from the
/// file keep their defaults. Every problem is an InputError "FILE:LINE: path.key: what".
void ReadRobotConfig(ConfigNode& node, RobotConfig& config);
void ReadCameraConfig(ConfigNode& node, CameraConfig& config);
void ReadSceneConfig(ConfigNode& node, SceneConfig& config);
void ReadSensorConfig(ConfigNode& node, SensorConfig& config);
void ReadCalibrationProcedureConfig(ConfigNode& node, CalibrationProcedureConfig& config);
void ReadDriveConfig(ConfigNode& node, DriveConfig& config);
void ReadDetectorConfig(ConfigNode& node, core::MarkerDetectorConfig& config);
/// `tracker:` max_markers and pair {enabled, key: size | brightness, min_distance_px, max_distance_px}.
void ReadTrackerConfig(ConfigNode& node, core::MarkerTrackerConfig& config);

}  // namespace navcal::sim
