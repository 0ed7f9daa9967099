#pragma once

#include <functional>

#include <CLI/CLI.hpp>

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
void AddConvertCommand(CLI::App& app, CommandRun* run);
void AddBenchCommand(CLI::App& app, CommandRun* run);
void AddReplayTelemetryCommand(CLI::App& app, CommandRun* run);
void AddTrackCommand(CLI::App& app, CommandRun* run);
void AddCapturePointsCommand(CLI::App& app, CommandRun* run);
void AddRenderFrameCommand(CLI::App& app, CommandRun* run);
/// `sweep`, `sweep-job` and `sweep-merge` (cmd_sweep.cpp).
void AddSweepCommands(CLI::App& app, CommandRun* run);

}  // namespace navcal::tools
