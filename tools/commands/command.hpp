#pragma once

#include <functional>
#include <string>

#include <CLI/CLI.hpp>

#include "tools/commands/command_table.hpp"

namespace navcal::tools {

/// What a subcommand does once its arguments are parsed; returns the exit status.
using CommandRun = std::function<int()>;

/// The --help line of subcommand `name`, from the command table.
inline std::string Describe(std::string_view name) { return std::string(CommandDescription(name)); }

/// Parses the command line into `app` and runs the chosen subcommand, mapping errors to exit
/// status: 0 success, 2 bad input or usage (one line on stderr), 1 any other failure.
int RunCommandLine(CLI::App& app, const CommandRun& run, int argc, char** argv);

/// Each subcommand lives in its own cmd_NAME.cpp and adds itself to the app with one of these.
/// It sets `*run` from its callback; main() runs it and maps errors to exit codes.
void AddRunCommand(CLI::App& app, CommandRun* run);
void AddSimulateCommand(CLI::App& app, CommandRun* run);
void AddCalibrateCommand(CLI::App& app, CommandRun* run);
void AddMapCommand(CLI::App& app, CommandRun* run);
void AddDetectCommand(CLI::App& app, CommandRun* run);
void AddEvaluateCommand(CLI::App& app, CommandRun* run);
void AddConvertCommand(CLI::App& app, CommandRun* run);
void AddBenchCommand(CLI::App& app, CommandRun* run);
void AddReplayTelemetryCommand(CLI::App& app, CommandRun* run);
void AddTrackCommand(CLI::App& app, CommandRun* run);
void AddCapturePointsCommand(CLI::App& app, CommandRun* run);
void AddRenderFrameCommand(CLI::App& app, CommandRun* run);
/// `sweep`, `sweep-job` and `sweep-merge` (cmd_sweep.cpp).
void AddSweepCommands(CLI::App& app, CommandRun* run);

}  // namespace navcal::tools
