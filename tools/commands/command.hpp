#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "core/base/error.hpp"
#include "sim/robot/drivers.hpp"

namespace navcal::tools {

/// What a subcommand does once its arguments are parsed; returns the exit status.
using CommandRun = std::function<int()>;

/// Each subcommand lives in its own cmd_NAME.cpp and adds itself to the app with one of these.
/// It sets `*run` from its callback; main() runs it and maps errors to exit codes.
void AddRunCommand(CLI::App& app, CommandRun* run);
void AddSimulateCommand(CLI::App& app, CommandRun* run);
void AddCalibrateCommand(CLI::App& app, CommandRun* run);
void AddMapCommand(CLI::App& app, CommandRun* run);
void AddDetectCommand(CLI::App& app, CommandRun* run);
void AddEvaluateCommand(CLI::App& app, CommandRun* run);
void AddBenchCommand(CLI::App& app, CommandRun* run);
void AddReplayTelemetryCommand(CLI::App& app, CommandRun* run);
void AddTrackCommand(CLI::App& app, CommandRun* run);
void AddCapturePointsCommand(CLI::App& app, CommandRun* run);
void AddRenderFrameCommand(CLI::App& app, CommandRun* run);
/// `sweep`, `sweep-job` and `sweep-merge` (cmd_sweep.cpp).
void AddSweepCommands(CLI::App& app, CommandRun* run);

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
