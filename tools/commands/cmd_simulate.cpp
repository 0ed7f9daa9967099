// navcal simulate SCENARIO.yaml --out DIR [--seed N]: only the recording of the drives.
#include <iostream>

#include "sim/camera/camera.hpp"
#include "sim/scenario/scenario.hpp"
#include "tools/commands/command.hpp"
#include "tools/commands/route_named.hpp"
#include "tools/pipeline/simulation_run.hpp"

namespace navcal::tools {
namespace {

struct SimulateOptions {
  std::string scenario, out;
  std::optional<std::uint64_t> seed;
};

int RunSimulate(const SimulateOptions& o) {
  sim::Scenario scenario = sim::LoadScenario(o.scenario);
  if (o.seed) scenario.seed = *o.seed;
  sim::SimulatedCamera camera(scenario.camera, scenario.scene, scenario.sensor, DriveCameraSeed(scenario));
  const sim::DriveSession session =
      WithRouteNamed(o.scenario, [&] { return SimulateRecording(scenario, camera, o.out); });
  std::cerr << "recorded " << session.frames << " frames, " << session.simulated_s << " s, " << session.path_length_m
            << " m driven, to " << o.out << "\n";
  return 0;
}

}  // namespace

void AddSimulateCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand("simulate", Describe("simulate"));
  cmd->add_option("scenario", options->scenario, "scenario file (YAML)")->required();
  cmd->add_option("--out", options->out, "recording folder to write")->required();
  cmd->add_option("--seed", options->seed, "override the scenario's seed");
  cmd->callback([options, run] { *run = [options] { return RunSimulate(*options); }; });
}

}  // namespace navcal::tools
