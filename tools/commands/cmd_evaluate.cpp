// navcal evaluate --recording DIR --calib CALIB.yaml --out DIR2
// navcal evaluate --truth TRUTH --estimate EST --out DIR2
// The first analyses a recording (real or simulated, the same code as `navcal run`).
// The drift metrics for two trajectories (TUM or CSV t_s,x_mm,y_mm[,theta_rad]); the estimate's
// times are matched to the truth's by interpolation after an estimated offset.
#include "core/base/error.hpp"
#include "core/evaluation/trajectory.hpp"
#include "tools/commands/command.hpp"
#include "tools/pipeline/recording_evaluation.hpp"
#include "tools/report/evaluation_json.hpp"
#include "tools/report/report_html.hpp"

namespace navcal::tools {
namespace {

struct EvaluateOptions {
  std::string recording, calib;
  std::string truth, estimate, out;
  std::string align = "initial";
  double smooth_s = 0.0;
  std::optional<double> latency_s;
  double max_gap_s = 0.25;
};

core::EvaluationConfig MakeConfig(const EvaluateOptions& o) {
  core::EvaluationConfig config;
  config.alignment.method = ParseAlignmentMethod(o.align);
  config.reference_smoothing_s = o.smooth_s;
  config.max_gap_s = o.max_gap_s;
  if (o.latency_s) {
    config.estimate_latency = false;
    config.latency_s = *o.latency_s;
  }
  return config;
}

int RunEvaluateRecording(const EvaluateOptions& o) {
  const CalibrationFile calibration = ReadCalibrationFile(o.calib);
  const core::EvaluationConfig config = MakeConfig(o);
  const RecordingEvaluation evaluation =
      EvaluateRecordingDir(o.recording, calibration, core::CameraTrackConfig{}, config);
  nlohmann::json report = evaluation.report;
  report["inputs"] = {{"recording", o.recording}, {"calib", o.calib}};
  WriteEvaluationDir(o.out, evaluation, report);
  WriteReportHtml(o.out, report);
  return 0;
}

int RunEvaluateTrajectories(const EvaluateOptions& o) {
  const core::Trajectory truth = core::ReadTrajectory(o.truth);
  const core::Trajectory estimate = core::ReadTrajectory(o.estimate);
  const core::EvaluationConfig config = MakeConfig(o);
  const core::EvaluationResult result = core::EvaluateTrajectories(truth, estimate, config);
  if (!result.alignment) throw core::InputError(o.estimate + ": " + result.alignment_note);
  nlohmann::json report = EvaluationReportJson(result, config);
  report["inputs"] = {{"truth", o.truth}, {"estimate", o.estimate}};
  WriteEvaluationOutputs(o.out, report, result);
  return 0;
}

}  // namespace

void AddEvaluateCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "drift analysis of a recording, or of a ground-truth trajectory against an estimate");
  auto* recording =
      cmd->add_option("--recording", options->recording, "recording folder (from navcal run, simulate or track)");
  auto* calib = cmd->add_option("--calib", options->calib, "floor calibration for the recording (CALIB.yaml)");
  auto* truth = cmd->add_option("--truth", options->truth,
                                "reference trajectory (TUM .tum/.txt or CSV t_s,x_mm,y_mm[,theta_rad])")
                    ->check(CLI::ExistingFile);
  auto* estimate =
      cmd->add_option("--estimate", options->estimate, "estimated trajectory (same formats)")->check(CLI::ExistingFile);
  recording->needs(calib)->excludes(truth)->excludes(estimate);
  truth->needs(estimate);
  cmd->add_option("--out", options->out, "output folder: report.json, errors.csv")->required();
  cmd->add_option("--align", options->align,
                  "alignment of the estimate: initial (first seconds/metres, default), known-start, whole "
                  "(diagnostic), none (same frame)");
  cmd->add_option("--smooth-s", options->smooth_s, "centred moving-average window on the truth, seconds (0: none)");
  cmd->add_option("--latency-s", options->latency_s, "fixed estimate-minus-truth latency instead of estimating it");
  cmd->add_option("--max-gap-s", options->max_gap_s, "no interpolation across truth gaps longer than this, seconds");
  cmd->callback([options, run] {
    if (options->recording.empty() && options->truth.empty()) {
      throw CLI::ValidationError("evaluate", "give --recording DIR --calib CALIB.yaml, or --truth F --estimate F");
    }
    *run = [options] {
      return options->recording.empty() ? RunEvaluateTrajectories(*options) : RunEvaluateRecording(*options);
    };
  });
}

}  // namespace navcal::tools
