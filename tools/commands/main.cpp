// navcal-all: every subcommand in one process (the launcher `navcal` hands it all but the light
// ones). Thin subcommands (cmd_*.cpp) parse arguments and call the libraries.
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "tools/commands/command.hpp"

int main(int argc, char** argv) try {
  CLI::App app{"navcal: measure a mobile robot's navigation error with a fixed overhead camera", "navcal"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "navcal 0.1.0");
  navcal::tools::CommandRun run;
  // subcommands (one line each, in the order of the command table)
  navcal::tools::AddRunCommand(app, &run);
  navcal::tools::AddSimulateCommand(app, &run);
  navcal::tools::AddCalibrateCommand(app, &run);
  navcal::tools::AddMapCommand(app, &run);
  navcal::tools::AddDetectCommand(app, &run);
  navcal::tools::AddEvaluateCommand(app, &run);
  navcal::tools::AddConvertCommand(app, &run);
  navcal::tools::AddTrackCommand(app, &run);
  navcal::tools::AddReplayTelemetryCommand(app, &run);
  navcal::tools::AddCapturePointsCommand(app, &run);
  navcal::tools::AddSweepCommands(app, &run);
  navcal::tools::AddBenchCommand(app, &run);
  navcal::tools::AddRenderFrameCommand(app, &run);
  return navcal::tools::RunCommandLine(app, run, argc, argv);
} catch (const std::exception& e) {  // setting up the parser itself failed (out of memory)
  std::cerr << "navcal: error: " << e.what() << "\n";
  return 1;
}
