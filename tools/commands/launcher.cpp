// navcal: the launcher. `navcal --help`, `--version` and the light subcommands (calibrate, map)
// run here, in a process that loads only what they need (no OpenCV video or window libraries,
// no OSMesa, no FFmpeg: docs/architecture.md "Start-up"). Every other subcommand is handed,
// with the same arguments, to navcal-all beside this binary, which has them all.
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <string>
#include <string_view>

#include <CLI/CLI.hpp>

#include "tools/commands/command.hpp"

namespace {

// The subcommand the command line names: its first argument that is not an option.
std::string_view NamedCommand(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (!arg.empty() && arg[0] != '-') return arg;
  }
  return {};
}

bool RunsInLauncher(std::string_view name) {
  for (const auto& c : navcal::tools::kCommands)
    if (c.name == name) return c.in_launcher;
  return true;  // unknown: the launcher's parser reports it
}

[[noreturn]] void HandOver(char** argv) {
  std::error_code ec;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
  const std::filesystem::path launcher = ec ? std::filesystem::path(argv[0]) : self;
  const std::string all = launcher.parent_path() / "navcal-all";
  // What navcal-all names when it writes a command line for later (sweep job lists): the
  // launcher, the command users run.
  ::setenv("NAVCAL_LAUNCHER", launcher.c_str(), 1);
  execv(all.c_str(), argv);
  std::cerr << "navcal: error: cannot start " << all << ": " << std::strerror(errno) << "\n";
  std::exit(1);
}

}  // namespace

int main(int argc, char** argv) try {
  if (!RunsInLauncher(NamedCommand(argc, argv))) HandOver(argv);
  CLI::App app{"navcal: measure a mobile robot's navigation error with a fixed overhead camera", "navcal"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "navcal 0.1.0");
  navcal::tools::CommandRun run;
  for (const auto& c : navcal::tools::kCommands) {
    if (c.name == "calibrate") {
      navcal::tools::AddCalibrateCommand(app, &run);
    } else if (c.name == "map") {
      navcal::tools::AddMapCommand(app, &run);
    } else {
      // Listed for --help only: a command line that names it never reaches this parser.
      app.add_subcommand(std::string(c.name), std::string(c.description));
    }
  }
  return navcal::tools::RunCommandLine(app, run, argc, argv);
} catch (const std::exception& e) {  // setting up the parser itself failed (out of memory)
  std::cerr << "navcal: error: " << e.what() << "\n";
  return 1;
}
