#pragma once

#include <string>

#include "core/base/error.hpp"
#include "sim/robot/drivers.hpp"

namespace navcal::tools {

/// Runs `drive` (a simulation of the scenario in `scenario_file`); a route waypoint the robot
/// cannot reach becomes an InputError naming the file and the route key.
template <typename Drive>
auto WithRouteNamed(const std::string& scenario_file, Drive&& drive) {
  try {
    return drive();
  } catch (const sim::UnreachableWaypoint& e) {
    throw core::InputError(scenario_file + ": drive.route_x_mm/route_y_mm[" + std::to_string(e.index()) +
                           "]: " + e.what());
  }
}

}  // namespace navcal::tools
