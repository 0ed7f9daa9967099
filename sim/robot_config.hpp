#pragma once

#include "sim/config_reader.hpp"

namespace navcal::sim {

/// The simulated robot: body, drive train, firmware (see the simulated-robot issue).
struct RobotConfig {
  double wheel_radius_m = 0.035;  ///< nominal wheel radius (what the firmware assumes), metres
  double track_m = 0.17;          ///< nominal distance between the wheel contact points, metres
};

/// Reads the `robot:` section into `config` (fields absent in the file keep their defaults).
void ReadRobotConfig(ConfigNode& node, RobotConfig& config);

}  // namespace navcal::sim
