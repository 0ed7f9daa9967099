// navcal replay-telemetry --recording DIR --to URI: plays DIR/telemetry.log into a serial port or a
// UDP address at its recorded pace, so that a lab can test its setup without the robot.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "core/base/error.hpp"
#include "tools/commands/command.hpp"
#include "tools/io/telemetry_sources.hpp"

namespace navcal::tools {
namespace {

struct ReplayTelemetryOptions {
  std::string recording, to;
};

int RunReplayTelemetry(const ReplayTelemetryOptions& o) {
  const std::filesystem::path log = std::filesystem::path(o.recording) / "telemetry.log";
  if (!std::filesystem::is_directory(o.recording)) throw core::InputError(o.recording + ": no such recording folder");
  if (!std::filesystem::is_regular_file(log)) throw core::InputError(log.string() + ": no telemetry log in recording");
  const std::unique_ptr<TelemetrySink> sink = OpenTelemetrySink(o.to);
  TelemetrySourceConfig config;
  config.file_realtime = true;  // host receive time differences give the pace
  FileTelemetrySource source(ParseTelemetryUri("file:" + log.string()), config);

  const auto start = std::chrono::steady_clock::now();
  long long sent = 0;
  while (!source.finished()) {
    const auto line = source.Next(std::chrono::milliseconds(1000));
    // A log line without host time comes out empty: there is nothing to replay.
    if (!line || line->text.empty()) continue;
    sink->Write(line->text);
    ++sent;
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cerr << "navcal replay-telemetry: sent " << sent << " lines in " << wall_s << " s to " << sink->Describe()
            << "\n";
  return 0;
}

}  // namespace

void AddReplayTelemetryCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<ReplayTelemetryOptions>();
  CLI::App* cmd = app.add_subcommand("replay-telemetry", Describe("replay-telemetry"));
  cmd->add_option("--recording", options->recording, "recording folder holding telemetry.log")->required();
  cmd->add_option("--to", options->to, "serial:PATH:BAUD or udp:[HOST:]PORT")->required();
  cmd->callback([options, run] { *run = [options] { return RunReplayTelemetry(*options); }; });
}

}  // namespace navcal::tools
