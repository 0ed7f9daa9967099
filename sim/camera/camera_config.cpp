#include "sim/camera/camera_config.hpp"

#include "core/base/config_check.hpp"

namespace navcal::sim {

void CameraConfig::Validate() const {
  const core::ConfigCheck check("camera");
  CameraFields(check, *this);
}

void SceneConfig::Validate() const {
  const core::ConfigCheck check("scene");
  SceneFields(check, *this);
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
