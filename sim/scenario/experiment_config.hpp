#pragma once

#include <string>
#include <vector>

#include "core/detection/marker_detector.hpp"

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

  /// At least 4 reference points (a rule across reference_x_mm and reference_y_mm).
  bool EnoughReferencePoints() const { return reference_x_mm.size() * reference_y_mm.size() >= 4; }
  /// Throws core::InputError naming the first bad field ("calibration.FIELD: ...").
  void Validate() const;
};

/// The fields of the `calibration:` section with their ranges (`grid` and `order` are the
/// reader's forms): the one definition that Validate() and the scenario reader both run.
template <class Visitor, class Config>
void CalibrationProcedureFields(Visitor& v, Config& c) {
  v.Numbers("reference_x_mm", c.reference_x_mm, 0, -1e5, 1e5);
  v.Numbers("reference_y_mm", c.reference_y_mm, 0, -1e5, 1e5);
  v.Integer("control_points", c.control_points, 0, 10000);
  v.Number("control_margin_mm", c.control_margin_mm, 0.0, 1e4);
  v.Number("tape_sigma_mm", c.tape_sigma_mm, 0.0, 100.0);
  v.Integer("frames", c.frames, 1, 1000);
  v.Choice("model", c.model, {"poly", "radial", "auto"});
}

/// The drives: the paper's 10 m route, then a long "operator" drive, in one odometry run.
struct DriveConfig {
  std::vector<double> start_mm = {330.0, 472.0};  ///< start position (floor mm), the first reference point
  double start_heading_deg = 0.0;                 ///< start heading, degrees from the floor x axis
  std::vector<double> route_x_mm = {330, 1915, 1915, 330, 330, 1915, 1915, 330, 330};  ///< route waypoints x, mm
  std::vector<double> route_y_mm = {472, 472, 1259, 1259, 890, 890, 472, 472, 1259};   ///< route waypoints y, mm
  double route_speed_m_s = 0.3;          ///< pure pursuit cruise speed, m/s
  double operator_distance_m = 30.0;     ///< length of the operator drive after the route; 0: none
  double operator_max_speed_m_s = 0.35;  ///< m/s
  /// The rectangle the operator drive's random waypoints lie in: [x_min, y_min, x_max, y_max],
  /// floor mm (robots of a group may each get their own part of the field).
  std::vector<double> operator_area_mm = {250.0, 250.0, 1980.0, 1380.0};
  double tail_s = 1.0;  ///< recording continues this long after the last driver, seconds

  /// Throws core::InputError naming the first bad field ("drive.FIELD: ...").
  void Validate() const;
};

/// The fields of the `drive:` section with their ranges.
template <class Visitor, class Config>
void DriveFields(Visitor& v, Config& c) {
  v.Numbers("start_mm", c.start_mm, 2, -1e5, 1e5);
  v.Number("start_heading_deg", c.start_heading_deg, -360.0, 360.0);
  v.Numbers("route_x_mm", c.route_x_mm, 0, -1e5, 1e5);
  v.Numbers("route_y_mm", c.route_y_mm, 0, -1e5, 1e5);
  v.Require(c.route_x_mm.size() == c.route_y_mm.size(), "route_y_mm", "needs as many values as route_x_mm");
  v.Number("route_speed_m_s", c.route_speed_m_s, 0.01, 3.0);
  v.Number("operator_distance_m", c.operator_distance_m, 0.0, 10000.0);
  v.Number("operator_max_speed_m_s", c.operator_max_speed_m_s, 0.05, 3.0);
  v.Numbers("operator_area_mm", c.operator_area_mm, 4, -1e5, 1e5);
  v.Require(c.operator_area_mm.size() == 4 && c.operator_area_mm[2] >= c.operator_area_mm[0] + 300.0 &&
                c.operator_area_mm[3] >= c.operator_area_mm[1] + 300.0,
            "operator_area_mm", "expected [x_min, y_min, x_max, y_max] with sides of at least 300 mm");
  v.Number("tail_s", c.tail_s, 0.0, 60.0);
}

}  // namespace navcal::sim
