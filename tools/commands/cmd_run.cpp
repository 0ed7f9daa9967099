// navcal run SCENARIO.yaml --out DIR [--seed N] [--keep-video|--no-keep-video]: the whole experiment in simulation.
#include <iostream>

#include <fmt/format.h>

#include "sim/scenario/scenario.hpp"
#include "tools/commands/command.hpp"
#include "tools/commands/route_named.hpp"
#include "tools/pipeline/simulation_run.hpp"

namespace navcal::tools {
namespace {

struct RunOptions {
  std::string scenario, out;
  std::optional<std::uint64_t> seed;
  bool keep_video = false;     ///< --keep-video
  bool no_keep_video = false;  ///< --no-keep-video (neither: the scenario's keep_video)
};

int RunRun(const RunOptions& o) {
  sim::Scenario scenario = sim::LoadScenario(o.scenario);
  if (o.seed) scenario.seed = *o.seed;
  // RunExperiment fills calibration, truth and timing.
  const RunReport report = WithRouteNamed(o.scenario, [&] {
    return RunExperiment(scenario, o.out, true, o.keep_video || (scenario.keep_video && !o.no_keep_video));
  });
  const ModelFitReport& chosen = report.calibration->chosen;
  const DriftReport& drift = report.evaluation.drift;
  const TimingReport& timing = *report.timing;
  std::cout << fmt::format("calibration: {} {} control RMS {} mm against truth ({} mm against the measured points)\n",
                           chosen.model, chosen.order ? std::to_string(*chosen.order) : "",
                           FormatFigure(chosen.control ? chosen.control->control_rms_truth_mm : std::nullopt, "{:.2f}"),
                           FormatFigure(chosen.control ? chosen.control->control_rms_mm : std::nullopt, "{:.2f}"));
  std::cout << fmt::format("drift: {} mm/m over {} m (exact {} mm/m), max error {} mm\n",
                           FormatFigure(drift.rate_mm_per_m, "{:.3f}"), FormatFigure(drift.distance_m, "{:.1f}"),
                           FormatFigure(report.truth->drift_rate_mm_per_m, "{:.3f}"),
                           FormatFigure(drift.max_error_mm, "{:.1f}"));
  std::cout << fmt::format("{:.0f} s simulated in {:.1f} s ({:.1f}x real time); report: {}/report.html\n",
                           timing.simulated_s, timing.wall_s, timing.simulated_s / timing.wall_s, o.out);
  return 0;
}

}  // namespace

void AddRunCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = app.add_subcommand("run", Describe("run"));
  cmd->add_option("scenario", options->scenario, "scenario file (YAML)")->required();
  cmd->add_option("--out", options->out, "output folder")->required();
  cmd->add_option("--seed", options->seed, "override the scenario's seed");
  auto* keep = cmd->add_flag("--keep-video", options->keep_video,
                             "also keep the recording's lossless video (~150 KB a frame; without it the recording "
                             "keeps the detections, which `evaluate --recording` reads); default: the scenario's "
                             "keep_video (false unless it says true)");
  cmd->add_flag("--no-keep-video", options->no_keep_video, "keep no video even if the scenario says keep_video: true")
      ->excludes(keep);
  cmd->callback([options, run] { *run = [options] { return RunRun(*options); }; });
}

}  // namespace navcal::tools
