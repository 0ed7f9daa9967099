// navcal track (--camera N | --video F [--realtime]) --calib CALIB.yaml --telemetry URI --out DIR
//              [--view] [--view-out FILE.png] [--duration S]
// The live run on hardware: records, compares in real time, and at the end (duration, end of the
// video, SIGINT or SIGTERM) writes the report `navcal evaluate` gives on the recording.
#include <csignal>
#include <iostream>

#include <fmt/format.h>

#include "core/base/error.hpp"
#include "tools/commands/command.hpp"
#include "tools/commands/frame_source_flags.hpp"
#include "tools/pipeline/live_tracking.hpp"
#include "tools/report/run_report.hpp"

namespace navcal::tools {
namespace {

std::atomic<bool> g_stop{false};

extern "C" void OnStopSignal(int /*signal*/) { g_stop.store(true); }

/// Installs SIGINT/SIGTERM handlers that only set the stop flag, and restores the old ones.
class StopSignals {
 public:
  StopSignals() {
    struct sigaction action {};
    action.sa_handler = OnStopSignal;
    sigemptyset(&action.sa_mask);
    sigaction(SIGINT, &action, &old_int_);
    sigaction(SIGTERM, &action, &old_term_);
  }
  ~StopSignals() {
    sigaction(SIGINT, &old_int_, nullptr);
    sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {};
  struct sigaction old_term_ {};
};

int RunTrack(LiveTrackingConfig config) {
  if (!(config.duration_s >= 0)) throw core::InputError("--duration: must be >= 0 seconds");
  const CalibrationFile calibration = ReadCalibrationFile(config.calib_path);
  g_stop.store(false);
  const StopSignals signals;
  const LiveTrackingResult result = RunLiveTracking(config, calibration, g_stop);
  const DriftReport drift = result.report.get<RunReport>().evaluation.drift;
  std::cout << fmt::format("track: {} frames, {} telemetry lines in {:.1f} s (stopped by {})\n", result.frames,
                           result.telemetry_lines, result.wall_s, result.stopped_by);
  std::cout << fmt::format("drift: {} mm/m over {} m, max error {} mm; report: {}/report.html\n",
                           FormatFigure(drift.rate_mm_per_m, "{:.3f}"), FormatFigure(drift.distance_m, "{:.2f}"),
                           FormatFigure(drift.max_error_mm, "{:.1f}"), config.out_dir);
  return 0;
}

}  // namespace

void AddTrackCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<LiveTrackingConfig>();
  CLI::App* cmd = app.add_subcommand("track", Describe("track"));
  AddFrameSourceFlags(cmd, options->frames, false);
  cmd->add_flag("--realtime", options->realtime,
                "video: play at its recorded rate and stamp frames with the host clock, as a camera would");
  cmd->add_option("--calib", options->calib_path, "floor calibration (CALIB.yaml)")->required();
  cmd->add_option("--telemetry", options->telemetry_uri, "serial:PATH:BAUD, udp:[HOST:]PORT or file:telemetry.log")
      ->required();
  cmd->add_option("--out", options->out_dir, "output folder: report.json, report.html, recording/")->required();
  cmd->add_option("--duration", options->duration_s, "stop after this many seconds of frames (0: until the end)");
  cmd->add_flag("--view", options->view, "show the live overlay in a window (q or Esc stops)");
  cmd->add_option("--view-out", options->view_out, "write the final overlay to this PNG");
  cmd->callback([options, run] {
    if (options->frames.camera.empty() && options->frames.video.empty())
      throw CLI::ValidationError("track", "give --camera N or --video F");
    if (options->realtime && options->frames.video.empty()) throw CLI::ValidationError("--realtime", "needs --video");
    *run = [options] { return RunTrack(*options); };
  });
}

}  // namespace navcal::tools
