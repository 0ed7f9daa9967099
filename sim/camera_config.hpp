#pragma once

#include "sim/config_reader.hpp"

namespace navcal::sim {

/// The simulated overhead camera (see the synthetic-camera issue).
struct CameraConfig {
  double height_mm = 2644.0;  ///< height of the optical centre above the floor, mm (paper: 2644)
};

/// Reads the `camera:` section into `config`.
void ReadCameraConfig(ConfigNode& node, CameraConfig& config);

}  // namespace navcal::sim
