// navcal track (--camera N | --video F [--realtime]) --calib CALIB.yaml --telemetry URI --out DIR
//              [--view] [--view-out FILE.png] [--duration S]
//              [--robots N] [--led-pairs] [--camera-centre-mm X,Y,Z] [--calibration-height-mm H]
//              [--led-height-mm ID=MM,...]
// The live run on hardware: records, compares in real time, and at the end (duration, end of the
// video, SIGINT or SIGTERM) writes the report `navcal evaluate` gives on the recording.
#include <csignal>
#include <iostream>
#include <sstream>

#include <fmt/format.h>

#include "core/base/csv.hpp"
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

/// The group flags: as many markers as robots, two-LED markers, the geometry for LED heights.
struct GroupFlags {
  std::vector<std::string> telemetry;  ///< every --telemetry, in order
  int robots = 1;
  bool led_pairs = false;
  std::string camera_centre_mm;  ///< "x,y,z"
  double calibration_height_mm = 150.0;
  std::string led_heights_mm;  ///< "ID=MM,ID=MM"
};

double ParseNumber(const std::string& flag, const std::string& text, double lo, double hi) {
  const auto v = core::ParseFiniteDouble(text);
  if (!v || *v < lo || *v > hi)
    throw core::InputError(fmt::format("{}: '{}' is not a number in [{}, {}]", flag, text, lo, hi));
  return *v;
}

void ApplyGroupFlags(const GroupFlags& g, LiveTrackingConfig& config) {
  if (!g.telemetry.empty()) {
    config.telemetry_uri = g.telemetry.front();
    config.more_telemetry_uris.assign(g.telemetry.begin() + 1, g.telemetry.end());
  }
  config.track.tracker.max_markers = g.robots;
  config.track.tracker.pair.enabled = g.led_pairs;
  config.group.calibration_height_m = g.calibration_height_mm / 1000.0;
  if (!g.camera_centre_mm.empty()) {
    std::vector<std::string> parts;
    std::stringstream in(g.camera_centre_mm);
    for (std::string part; std::getline(in, part, ',');) parts.push_back(part);
    if (parts.size() != 3) throw core::InputError("--camera-centre-mm: '" + g.camera_centre_mm + "' is not X,Y,Z");
    const double x = ParseNumber("--camera-centre-mm", parts[0], -1e6, 1e6);
    const double y = ParseNumber("--camera-centre-mm", parts[1], -1e6, 1e6);
    const double z = ParseNumber("--camera-centre-mm", parts[2], 1.0, 1e6);
    config.group.camera_centre_m = Eigen::Vector3d(x, y, z) / 1000.0;
  }
  std::stringstream in(g.led_heights_mm);
  for (std::string item; std::getline(in, item, ',');) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw core::InputError("--led-height-mm: '" + item + "' is not ID=MM");
    const int id = static_cast<int>(ParseNumber("--led-height-mm", item.substr(0, eq), 0, 999));
    config.group.led_height_m[id] = ParseNumber("--led-height-mm", item.substr(eq + 1), 0.0, 1e5) / 1000.0;
  }
}

int RunTrack(LiveTrackingConfig config, const GroupFlags& group) {
  if (!(config.duration_s >= 0)) throw core::InputError("--duration: must be >= 0 seconds");
  ApplyGroupFlags(group, config);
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
  const RunReport report = result.report.get<RunReport>();
  if (report.robots && report.robots->size() > 1)
    for (const RobotReport& r : *report.robots)
      std::cout << fmt::format("robot {}: drift {} mm/m, association confidence {}{}\n", r.robot_id,
                               FormatFigure(r.drift.rate_mm_per_m, "{:.3f}"),
                               FormatFigure(r.association.confidence, "{:.3f}"), r.note ? " (" + *r.note + ")" : "");
  return 0;
}

}  // namespace

void AddTrackCommand(CLI::App& app, CommandRun* run) {
  auto options = std::make_shared<LiveTrackingConfig>();
  auto group = std::make_shared<GroupFlags>();
  CLI::App* cmd = app.add_subcommand("track", Describe("track"));
  AddFrameSourceFlags(cmd, options->frames, false);
  cmd->add_flag("--realtime", options->realtime,
                "video: play at its recorded rate and stamp frames with the host clock, as a camera would");
  cmd->add_option("--calib", options->calib_path, "floor calibration (CALIB.yaml)")->required();
  cmd->add_option("--telemetry", group->telemetry,
                  "serial:PATH:BAUD, udp:[HOST:]PORT or file:telemetry.log; give it once a link when the robots "
                  "have a link each")
      ->required();
  cmd->add_option("--out", options->out_dir, "output folder: report.json, report.html, recording/")->required();
  cmd->add_option("--duration", options->duration_s, "stop after this many seconds of frames (0: until the end)");
  cmd->add_flag("--view", options->view, "show the live overlay in a window (q or Esc stops)");
  cmd->add_option("--view-out", options->view_out, "write the final overlay to this PNG");
  cmd->add_option("--robots", group->robots, "robots in view: markers the tracker follows (default 1)")
      ->check(CLI::Range(1, 64));
  cmd->add_flag("--led-pairs", group->led_pairs,
                "each robot carries a two-LED marker (the larger LED is the main one)");
  cmd->add_option("--camera-centre-mm", group->camera_centre_mm,
                  "the camera's optical centre X,Y,Z on the floor frame, mm: corrects LED heights");
  cmd->add_option("--calibration-height-mm", group->calibration_height_mm,
                  "LED height of the robot the floor was calibrated with, mm (default 150)");
  cmd->add_option("--led-height-mm", group->led_heights_mm,
                  "each robot's LED height, ID=MM,ID=MM (default: as calibrated)");
  cmd->callback([options, group, run] {
    if (options->frames.camera.empty() && options->frames.video.empty())
      throw CLI::ValidationError("track", "give --camera N or --video F");
    if (options->realtime && options->frames.video.empty()) throw CLI::ValidationError("--realtime", "needs --video");
    *run = [options, group] { return RunTrack(*options, *group); };
  });
}

}  // namespace navcal::tools
