#include "sim/robot_config.hpp"

namespace navcal::sim {

void ReadRobotConfig(ConfigNode& node, RobotConfig& config) {
  node.Number("wheel_radius_m", config.wheel_radius_m, 0.005, 0.5);
  node.Number("track_m", config.track_m, 0.02, 2.0);
}

}  // namespace navcal::sim
