#include "sim/camera/camera_config.hpp"

#include "core/base/config_check.hpp"

namespace navcal::sim {

void CameraConfig::Validate() const {
  const core::ConfigCheck check("camera");
  CameraFields(check, *this);
}

RobotLook SceneConfig::Look(int robot_index) const {
  if (robot_index >= 0 && static_cast<std::size_t>(robot_index) < robot_looks.size())
    return robot_looks[static_cast<std::size_t>(robot_index)];
  RobotLook look;
  look.body_length_m = body_length_m;
  look.body_width_m = body_width_m;
  look.body_height_m = body_height_m;
  look.axle_offset_x_m = axle_offset_x_m;
  look.led_offset_x_m = led_offset_x_m;
  look.led_offset_y_m = led_offset_y_m;
  look.led_height_m = led_height_m;
  look.led_diameter_mm = led_diameter_mm;
  return look;
}

void SceneConfig::Validate() const {
  const core::ConfigCheck check("scene");
  SceneFields(check, *this);
  check.Each("robot_looks", robot_looks, RobotLook{}, [](auto& n, auto& look) { RobotLookFields(n, look); });
}

void SensorConfig::Validate() const {
  const core::ConfigCheck check("sensor");
  SensorFields(check, *this);
}

CameraConfig WithoutDistortion(CameraConfig config) {
  LensConfig& l = config.lens;
  l.k1 = l.k2 = l.k3 = l.p1 = l.p2 = l.s1 = l.s2 = l.s3 = l.s4 = l.tau_x_rad = l.tau_y_rad = 0.0;
  return config;
}

}  // namespace navcal::sim
