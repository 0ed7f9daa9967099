#pragma once

#include <string>
#include <vector>

#include "core/detection/marker_detector.hpp"
#include "sim/scenario/config_reader.hpp"

namespace navcal::sim {

/// The calibration procedure of the source experiment: the robot is placed at each reference
/// point of a grid and at random control points, and the marker pixel is averaged at each.
struct CalibrationProcedureConfig {
  std::vector<double> reference_x_mm = {330, 647, 964, 1281, 1598, 1915};  ///< grid columns, floor mm
  std::vector<double> reference_y_mm = {472, 890, 1259};                   ///< grid rows, floor mm
  int control_points = 10;          ///< arbitrary validation points, drawn inside the grid's box
  double control_margin_mm = 60.0;  ///< control points keep this far inside the grid's box, mm
  double tape_sigma_mm = 1.0;       ///< error of the measured floor coordinates (laser +-2 mm read as 2 sigma), mm
  int frames = 10;                  ///< frames averaged per point (0.4 s at 25 Hz)
  std::string model = "auto";       ///< poly, radial or auto (navcal's choice)
  int order = 0;                    ///< polynomial order when model is poly; 0 = by leave-one-out
};

/// The drives: the paper's 10 m route, then a long "operator" drive, in one odometry run.
struct DriveConfig {
  std::vector<double> start_mm = {330.0, 472.0};  ///< start position (floor mm), the first reference point
  double start_heading_deg = 0.0;                 ///< start heading, degrees from the floor x axis
  std::vector<double> route_x_mm = {330, 1915, 1915, 330, 330, 1915, 1915, 330, 330};  ///< route waypoints x, mm
  std::vector<double> route_y_mm = {472, 472, 1259, 1259, 890, 890, 472, 472, 1259};   ///< route waypoints y, mm
  double route_speed_m_s = 0.3;          ///< pure pursuit cruise speed, m/s
  double operator_distance_m = 30.0;     ///< length of the operator drive after the route; 0: none
  double operator_max_speed_m_s = 0.35;  ///< m/s
  double tail_s = 1.0;                   ///< recording continues this long after the last driver, seconds
};

/// Reads `calibration:` and `drive:` and `detector:` sections.
void ReadCalibrationProcedureConfig(ConfigNode& node, CalibrationProcedureConfig& config);
void ReadDriveConfig(ConfigNode& node, DriveConfig& config);
void ReadDetectorConfig(ConfigNode& node, core::MarkerDetectorConfig& config);

}  // namespace navcal::sim
