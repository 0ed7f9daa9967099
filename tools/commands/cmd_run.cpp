// navcal run SCENARIO.yaml --out DIR [--seed N]: the whole experiment in simulation.
#include <iostream>

#include <fmt/format.h>

#include "sim/scenario/scenario.hpp"
#include "tools/commands/command.hpp"
#include "tools/pipeline/simulation_run.hpp"

namespace navcal::tools {
namespace {

struct RunOptions {
  std::string scenario, out;
  std::optional<std::uint64_t> seed;
};

std::string Figure(const nlohmann::json& j, const char* fmt_text) {
  return j.is_number() ? fmt::format(fmt::runtime(fmt_text), j.get<double>()) : std::string("n/a");
}

int RunRun(const RunOptions& o) {
  sim::Scenario scenario = sim::LoadScenario(o.scenario);
  if (o.seed) scenario.seed = *o.seed;
  const nlohmann::json report = WithRouteNamed(o.scenario, [&] { return RunExperiment(scenario, o.out, true); });
  const auto& chosen = report["calibration"]["chosen"];
  std::cout << fmt::format(
      "calibration: {} {} control RMS {} mm against truth ({} mm against the measured points)\n",
      chosen["model"].get<std::string>(), chosen["order"].is_null() ? "" : std::to_string(chosen["order"].get<int>()),
      Figure(chosen["control_rms_truth_mm"], "{:.2f}"), Figure(chosen["control_rms_mm"], "{:.2f}"));
  std::cout << fmt::format(
      "drift: {} mm/m over {} m (exact {} mm/m), max error {} mm\n", Figure(report["drift"]["rate_mm_per_m"], "{:.3f}"),
      Figure(report["drift"]["distance_m"], "{:.1f}"), Figure(report["truth"]["drift_rate_mm_per_m"], "{:.3f}"),
      Figure(report["drift"]["max_error_mm"], "{:.1f}"));
  const double speed = report["timing"]["simulated_s"].get<double>() / report["timing"]["wall_s"].get<double>();
  std::cout << fmt::format("{:.0f} s simulated in {:.1f} s ({:.1f}x real time); report: {}/report.html\n",
                           report["timing"]["simulated_s"].get<double>(), report["timing"]["wall_s"].get<double>(),
                           speed, o.out);
  return 0;
}

}  // namespace

void AddRunCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", "the whole experiment in simulation: calibration, drives, drift report");
  cmd->add_option("scenario", options->scenario, "scenario file (YAML)")->required();
  cmd->add_option("--out", options->out, "output folder")->required();
  cmd->add_option("--seed", options->seed, "override the scenario's seed");
  cmd->callback([options, run] { *run = [options] { return RunRun(*options); }; });
}

}  // namespace navcal::tools
