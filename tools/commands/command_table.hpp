#pragma once

#include <string_view>

namespace navcal::tools {

/// One subcommand: its name and the line `navcal --help` shows for it.
struct CommandInfo {
  std::string_view name;
  std::string_view description;
  /// Runs inside the launcher `navcal` itself: needs none of the video, window or simulator
  /// libraries (the launcher hands every other subcommand to navcal-all, which loads them).
  bool in_launcher = false;
};

/// Every subcommand, in the order `navcal --help` lists them (that of docs/design.md).
inline constexpr CommandInfo kCommands[] = {
    {"run", "the whole experiment in simulation: calibration, drives, drift report"},
    {"simulate", "only the recording: video, frame times, telemetry, ground truth"},
    {"calibrate", "fit pixel -> floor from a reference table", true},
    {"map", "apply a calibration to pixel coordinates", true},
    {"detect", "marker centroids per frame from a video, camera or image sequence"},
    {"evaluate", "drift analysis of a recording, or of a ground-truth trajectory against an estimate"},
    {"convert", "a trajectory file to TUM, CSV, KITTI or MCAP (by --out's extension)"},
    {"track", "live run on hardware: record, compare in real time, report"},
    {"replay-telemetry", "play a recording's telemetry into a serial port or UDP address"},
    {"capture-points", "averaged marker pixel at each reference floor point"},
    {"sweep", "tuning sweep over scenario parameters: a local worker pool (resumable), or a Slurm job array"},
    {"sweep-job", "run one job of a sweep alone; writes DIR/jobs/ID.json"},
    {"sweep-merge",
     "build DIR/results.csv and DIR/summary.html from the jobs that finished and list the missing ones; exit status 0 "
     "when every job finished, 1 when some are missing"},
    {"bench", "speed measurements"},
    {"render-frame", "render one simulated camera frame of a scenario"},
};

/// The description of subcommand `name` (the table's one definition); empty if there is none.
constexpr std::string_view CommandDescription(std::string_view name) {
  for (const auto& c : kCommands)
    if (c.name == name) return c.description;
  return {};
}

}  // namespace navcal::tools
