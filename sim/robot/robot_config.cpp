#include "sim/robot/robot_config.hpp"

#include "core/base/config_check.hpp"

namespace navcal::sim {

void RobotConfig::Validate() const {
  const core::ConfigCheck check("robot");
  RobotFields(check, *this);
}

}  // namespace navcal::sim
