// navcal: the command. Thin subcommands (cmd_*.cpp) parse arguments and call the libraries.
// Exit status: 0 success, 2 bad input or usage (one line on stderr), 1 any other failure.
#include <cstdio>
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "core/base/error.hpp"
#include "tools/commands/command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"navcal: measure a mobile robot's navigation error with a fixed overhead camera"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "navcal 0.1.0");
  navcal::tools::CommandRun run;
  // subcommands (one line each, in the order of DESIGN.md)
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

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "navcal: " << e.what() << "\n";
    return 2;
  }
  try {
    return run ? run() : 2;
  } catch (const navcal::core::InputError& e) {
    std::cerr << "navcal: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "navcal: error: " << e.what() << "\n";
    return 1;
  }
}
