#pragma once

#include <atomic>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "core/evaluation/camera_track.hpp"
#include "core/evaluation/evaluation.hpp"
#include "tools/io/calibration_file.hpp"
#include "tools/io/frame_source_options.hpp"
#include "tools/pipeline/group_evaluation.hpp"
#include "tools/pipeline/live_comparison.hpp"

namespace navcal::tools {

/// Where `navcal track` takes its data from and what it writes.
struct LiveTrackingConfig {
  FrameSourceOptions frames;                     ///< --camera or --video (frame times from frames.csv beside it)
  bool realtime = false;                         ///< video: pace at its recorded rate, stamp with host time
  std::string telemetry_uri;                     ///< serial:PATH:BAUD, udp:[HOST:]PORT or file:PATH
  std::vector<std::string> more_telemetry_uris;  ///< further links (one per robot), merged by arrival time
  std::string out_dir;                           ///< DIR: report.json, report.html, DIR/recording/
  std::string calib_path;                        ///< the calibration's file, for the report's `inputs`
  double duration_s = 0.0;                       ///< stop after this much frame time, seconds; 0: until the end
  bool view = false;                             ///< an OpenCV window with the overlay
  std::string view_out;                          ///< write the final overlay to this PNG; empty: none
  double first_line_wait_s = 10.0;               ///< realtime video + live link: wait this long for telemetry, s
  double drain_quiet_s = 1.0;         ///< after a video ends, read a live link until it is quiet this long, s
  double drain_max_s = 3.0;           ///< ...but at most this long, seconds
  core::CameraTrackConfig track;      ///< detector and tracker
  core::EvaluationConfig evaluation;  ///< the final report's (nominal odometry from the video's meta.yaml)
  LiveComparisonConfig comparison;
  /// Several robots: the camera centre and LED heights for the final report (a video's
  /// meta.yaml supplies them when this has no camera centre).
  GroupGeometry group;
};

/// Every telemetry source of a run: telemetry_uri, then more_telemetry_uris.
std::vector<std::string> TelemetryUris(const LiveTrackingConfig& config);

/// How a live run ended and what it measured.
struct LiveTrackingResult {
  std::string stopped_by;  ///< "end" (video or camera finished), "duration", "signal", "window"
  std::int64_t frames = 0;
  std::int64_t telemetry_lines = 0;
  double wall_s = 0.0;
  nlohmann::json report;  ///< as written to DIR/report.json
};

/// `navcal track`: frames and telemetry in, detection and pixel -> floor per frame, a running
/// comparison on the status line and in the view, the recording DIR/recording written as data
/// arrives (flushed at least once a second), and at the end the report `navcal evaluate` gives on
/// that recording (DIR/report.json, report.html, trajectories). `stop` (set by a signal handler)
/// ends the run cleanly. Throws InputError for bad input.
LiveTrackingResult RunLiveTracking(const LiveTrackingConfig& config, const CalibrationFile& calibration,
                                   const std::atomic<bool>& stop);

}  // namespace navcal::tools
