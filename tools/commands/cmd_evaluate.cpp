// navcal evaluate --recording DIR --calib CALIB.yaml --out DIR2 [--camera-source auto|video|detections]
// navcal evaluate --truth TRUTH --estimate EST --out DIR2 [--format F] [--truth-times F] [--estimate-times F]
//                 [--truth-topic T] [--estimate-topic T] [--frame F --child-frame C] [--segments L1,..|kitti]
//                 [--latency-s auto|X] [--allow-3d] [--align-scale]
// The first analyses a recording (real or simulated, the same code as `navcal run`), from its video
// or, without one (or with --camera-source detections), from the markers its tracker recorded. The second
// compares two trajectory files of any format navcal reads (TUM, KITTI, CSV, MCAP bags), told by
// content; the estimate's times are matched to the truth's by interpolation.
#include <iostream>
#include <sstream>

#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/trajectory/trajectory_file.hpp"
#include "tools/commands/command.hpp"
#include "tools/pipeline/group_evaluation.hpp"
#include "tools/pipeline/recording_evaluation.hpp"
#include "tools/report/evaluation_outputs.hpp"

namespace navcal::tools {
namespace {

struct EvaluateOptions {
  std::string recording, calib;
  std::string truth, estimate, out;
  std::string format = "auto";
  std::string truth_times, estimate_times, truth_topic, estimate_topic, frame, child_frame;
  std::string align = "initial";
  std::string segments;
  std::string latency = "default";
  std::string camera_source = "auto";
  bool allow_3d = false, align_scale = false;
  double smooth_s = 0.0;
  double max_gap_s = 0.25;
};

/// `--segments`: "kitti" or comma-separated lengths in metres.
void ParseSegments(const std::string& text, core::DriftConfig& drift) {
  if (text.empty()) return;
  if (text == "kitti") {
    drift.segment_definition = core::SegmentDefinition::kKitti;
    return;
  }
  drift.segment_lengths_m.clear();
  std::stringstream in(text);
  for (std::string item; std::getline(in, item, ',');) {
    const auto v = core::ParseFiniteDouble(item);
    if (!v || *v <= 0.0)
      throw core::InputError("--segments: '" + item + "' is not a length in metres > 0 (or use kitti)");
    drift.segment_lengths_m.push_back(*v);
  }
}

core::EvaluationConfig MakeConfig(const EvaluateOptions& o) {
  core::EvaluationConfig config;
  config.alignment.method = ParseAlignmentMethod(o.align);
  config.alignment.with_scale = o.align_scale;
  config.reference_smoothing_s = o.smooth_s;
  config.max_gap_s = o.max_gap_s;
  config.allow_3d = o.allow_3d;
  if (o.latency == "auto") {
    config.latency_mode = core::LatencyMode::kAuto;
  } else if (o.latency != "default") {
    const auto v = core::ParseFiniteDouble(o.latency);
    if (!v) throw core::InputError("--latency-s: '" + o.latency + "' is neither auto nor a number of seconds");
    config.latency_mode = core::LatencyMode::kFixed;
    config.latency_s = *v;
  }
  ParseSegments(o.segments, config.drift);
  config.Validate();
  return config;
}

int RunEvaluateRecording(const EvaluateOptions& o) {
  const CalibrationFile calibration = ReadCalibrationFile(o.calib);
  const core::EvaluationConfig config = MakeConfig(o);
  const CameraSource source = ParseCameraSource(o.camera_source);
  const auto say_source = [](const CameraReport& camera) {
    std::cout << (camera.source == std::string("detections")
                      ? "camera: the recorded detections (detections.csv, track_events.csv)"
                      : "camera: markers detected anew in the recording's video (video.mkv)")
              << ", " << camera.detections << " in " << camera.frames << " frames\n";
  };
  if (auto group = EvaluateGroupRecordingDir(o.recording, calibration, core::CameraTrackConfig{}, config, source)) {
    say_source(*group->report.camera);
    for (const RobotReport& r : *group->report.robots)
      std::cout << "robot " << r.robot_id << ": drift " << FormatFigure(r.drift.rate_mm_per_m, "{:.3f}")
                << " mm/m, association confidence " << FormatFigure(r.association.confidence, "{:.3f}")
                << (r.note ? " (" + *r.note + ")" : std::string()) << "\n";
    group->report.inputs = {{"recording", o.recording}, {"calib", o.calib}};
    WriteGroupDir(o.out, group->group, group->report);
    return 0;
  }
  const RecordingEvaluation evaluation =
      EvaluateRecordingDir(o.recording, calibration, core::CameraTrackConfig{}, config, source);
  RunReport report = evaluation.report;
  say_source(*report.camera);
  report.inputs = {{"recording", o.recording}, {"calib", o.calib}};
  WriteEvaluationDir(o.out, evaluation, report);
  return 0;
}

core::PoseTrack ReadInput(const std::string& path, const EvaluateOptions& o, const std::string& times,
                          const std::string& topic) {
  core::TrajectoryReadConfig read;
  read.format = core::ParseTrajectoryFormat(o.format);
  read.times_path = times;
  read.mcap = {topic, o.frame, o.child_frame};
  core::PoseTrack track = core::ReadPoseTrack(path, read);
  if (!track.note.empty()) std::cerr << "navcal: " << path << ": " << track.note << "\n";
  return track;
}

int RunEvaluateTrajectories(const EvaluateOptions& o) {
  const core::EvaluationConfig config = MakeConfig(o);
  const core::PoseTrack truth = ReadInput(o.truth, o, o.truth_times, o.truth_topic);
  const core::PoseTrack estimate = ReadInput(o.estimate, o, o.estimate_times, o.estimate_topic);
  const core::EvaluationResult result = core::EvaluateTrajectories(truth, estimate, config);
  if (!result.alignment) throw core::InputError(o.estimate + ": " + result.alignment_note);
  RunReport report = MakeRunReport(result, config);
  report.inputs = {{"truth", o.truth},
                   {"estimate", o.estimate},
                   {"truth_format", truth.format},
                   {"estimate_format", estimate.format},
                   {"truth_note", truth.note},
                   {"estimate_note", estimate.note}};
  WriteEvaluationOutputs(o.out, report, result);
  return 0;
}

}  // namespace

void AddEvaluateCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand("evaluate", Describe("evaluate"));
  auto* recording =
      cmd->add_option("--recording", options->recording, "recording folder (from navcal run, simulate or track)");
  auto* calib = cmd->add_option("--calib", options->calib, "floor calibration for the recording (CALIB.yaml)");
  auto* truth = cmd->add_option("--truth", options->truth,
                                "reference trajectory: TUM, KITTI poses, CSV t_s,x_mm,y_mm[,theta_rad] or an MCAP bag")
                    ->check(CLI::ExistingFile);
  auto* estimate =
      cmd->add_option("--estimate", options->estimate, "estimated trajectory (same formats)")->check(CLI::ExistingFile);
  recording->needs(calib)->excludes(truth)->excludes(estimate);
  truth->needs(estimate);
  cmd->add_option("--out", options->out, "output folder: report.json, errors.csv")->required();
  cmd->add_option("--format", options->format, "input format: auto (told by content, default), tum, kitti, csv, mcap");
  cmd->add_option("--truth-times", options->truth_times, "KITTI: the truth's times.txt (else frame k at k x 0.1 s)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--estimate-times", options->estimate_times, "KITTI: the estimate's times.txt")
      ->check(CLI::ExistingFile);
  cmd->add_option("--truth-topic", options->truth_topic, "MCAP: the truth's topic (default: the only pose topic)");
  cmd->add_option("--estimate-topic", options->estimate_topic, "MCAP: the estimate's topic");
  cmd->add_option("--frame", options->frame, "MCAP tf2_msgs/TFMessage: the transforms' header frame_id");
  cmd->add_option("--child-frame", options->child_frame, "MCAP tf2_msgs/TFMessage: the transforms' child_frame_id");
  cmd->add_option("--segments", options->segments,
                  "segment lengths in metres L1,L2,... (navcal's definition) or kitti (the KITTI devkit's)");
  cmd->add_option("--align", options->align,
                  "alignment of the estimate: initial (first seconds/metres, default), known-start, whole "
                  "(diagnostic), none (same frame)");
  cmd->add_flag("--align-scale", options->align_scale, "3-D whole-path alignment with scale (monocular estimates)");
  cmd->add_flag("--allow-3d", options->allow_3d, "evaluate the in-plane part of motion that is not planar");
  cmd->add_option("--smooth-s", options->smooth_s, "centred moving-average window on the truth, seconds (0: none)");
  cmd->add_option("--latency-s", options->latency,
                  "estimate-minus-truth latency: auto (estimated, applied when significant) or seconds; default 0 "
                  "when both inputs share their time stamps, else auto");
  cmd->add_option("--camera-source", options->camera_source,
                  "recording: where the marker pixels come from: auto (the video when there is one, else the "
                  "detections; default), video (detect anew), detections (as recorded: detections.csv)");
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
