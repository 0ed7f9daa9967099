// navcal detect (--video F | --camera N | --images GLOB) --out TRACK.csv [--track | --no-track]
// [options]: marker centres per frame (docs/detection.md track format), a summary on stderr.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core/utils/logger.hpp>

#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/detection/glare_mask.hpp"
#include "core/detection/marker_detector.hpp"
#include "core/detection/marker_tracker.hpp"
#include "core/io/frame_sources.hpp"
#include "core/io/track_csv.hpp"
#include "tools/commands/command.hpp"
#include "tools/commands/frame_source_flags.hpp"
#include "tools/io/frame_source_options.hpp"

namespace navcal::tools {
namespace {

struct DetectOptions {
  FrameSourceOptions frames;  ///< --video, --camera or --images, with the options every frame reader takes
  std::string out;
  std::string threshold = "auto";
  std::string centroid = "weighted";
  std::string two_led;  // "", "size" or "brightness"
  int min_size_px = 5;
  int max_markers = 1;
  double learn_mask_s = 0.0;
  std::optional<bool> track;  // unset: track videos and cameras, not image sequences
};

core::MarkerDetectorConfig DetectorConfig(const DetectOptions& o) {
  core::MarkerDetectorConfig c;
  if (o.threshold != "auto") {
    const auto value = core::ParseFiniteDouble(o.threshold);
    if (!value || *value < 1 || *value > 255 || *value != std::floor(*value)) {
      throw core::InputError("--threshold: '" + o.threshold + "' is neither 'auto' nor a grey level 1..255");
    }
    c.auto_threshold = false;
    c.threshold = static_cast<int>(*value);
  }
  c.centroid = core::ParseCentroidMode(o.centroid, "--centroid");
  if (o.min_size_px < 1) throw core::InputError("--min-size: must be >= 1 px, got " + std::to_string(o.min_size_px));
  c.min_width_px = c.min_height_px = o.min_size_px;
  if (o.max_markers < 1) throw core::InputError("--max-markers: must be >= 1, got " + std::to_string(o.max_markers));
  c.max_markers = std::max(c.max_markers, 2 * o.max_markers + 4);  // pairs and spare candidates
  c.Validate();
  return c;
}

core::MarkerTrackerConfig TrackerConfig(const DetectOptions& o) {
  core::MarkerTrackerConfig c;
  c.max_markers = o.max_markers;
  if (!o.two_led.empty()) {
    c.pair.enabled = true;
    if (o.two_led == "size") {
      c.pair.key = core::LedPairKey::kSize;
    } else if (o.two_led == "brightness") {
      c.pair.key = core::LedPairKey::kBrightness;
    } else {
      throw core::InputError("--two-led: '" + o.two_led + "' is not 'size' or 'brightness'");
    }
  }
  // Image files are independent frames unless --track says otherwise: every frame is searched
  // whole, and a marker may be anywhere in the next one (ids still follow the nearest marker).
  if (!o.track.value_or(o.frames.images.empty())) c = core::ForIndependentFrames(c);
  c.Validate();
  return c;
}

cv::Mat GreyOf(const core::Frame& frame, const core::FrameSource& source) {
  try {
    return core::ToGrey(frame.image);
  } catch (const core::InputError& e) {
    throw core::InputError(source.Describe() + ": frame " + std::to_string(frame.index) + ": " + e.what());
  }
}

int RunDetect(const DetectOptions& o) {
  // Our own messages name the problem; OpenCV's backend chatter (GStreamer, V4L2) would bury them.
  cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
  const auto detector_config = DetectorConfig(o);
  const auto tracker_config = TrackerConfig(o);
  if (o.learn_mask_s < 0) throw core::InputError("--learn-mask: seconds must be >= 0");
  auto source = OpenFrameSource(o.frames, "detect");

  // Static glare: learned over the first seconds. Files are read twice (learn, then detect from
  // the start); a camera cannot rewind, so its learning frames are not detected.
  core::GlareMask mask;
  std::int64_t learning_frames_skipped = 0;
  if (o.learn_mask_s > 0) {
    core::MarkerDetector probe(detector_config);
    std::optional<double> t0;
    const bool rewindable = o.frames.camera.empty();
    while (auto frame = source->Next()) {
      if (!t0) t0 = frame->t_s;
      if (frame->t_s - *t0 >= o.learn_mask_s) break;
      const cv::Mat grey = GreyOf(*frame, *source);
      mask.Learn(grey, probe.Detect(grey).threshold);
      if (!rewindable) ++learning_frames_skipped;
    }
    mask.Finish();
    if (rewindable) source = OpenFrameSource(o.frames, "detect");
  }

  core::MarkerTracker tracker(detector_config, tracker_config);
  if (mask.learned_frames() > 0) tracker.detector().SetGlareMask(&mask);
  core::TrackCsvWriter writer;
  std::int64_t frames = 0, frames_with_marker = 0, locks = 0, losses = 0, jumps = 0, occlusions = 0, reacquired = 0;
  while (auto frame = source->Next()) {
    ++frames;
    const cv::Mat grey = GreyOf(*frame, *source);
    const auto result = tracker.Process(grey, frame->index, frame->t_s);
    for (const auto& m : result.markers) writer.Add(frame->index, frame->t_s, m);
    frames_with_marker += !result.markers.empty();
    reacquired += result.reacquired;
    for (const auto& e : result.events) {
      if (e.kind == core::TrackEvent::Kind::kLock) {
        ++locks;
        continue;
      }
      ++losses;
      (e.reason == core::TrackEvent::Reason::kJump ? jumps : occlusions) += 1;
    }
  }
  writer.Write(o.out);
  std::cerr << "navcal detect: " << source->Describe() << ": " << frames << " frames, " << writer.rows()
            << " detections in " << frames_with_marker << " frames, " << locks << " locks, " << losses << " losses ("
            << jumps << " " << core::ReasonName(core::TrackEvent::Reason::kJump) << ", " << occlusions << " "
            << core::ReasonName(core::TrackEvent::Reason::kOcclusion) << "), " << reacquired << " re-acquired, "
            << source->corrupt_frames() << " corrupt frames skipped";
  if (mask.learned_frames() > 0) {
    std::cerr << ", glare mask " << mask.masked_pixels() << " px from " << mask.learned_frames() << " frames";
    if (learning_frames_skipped > 0) std::cerr << " (not detected)";
  }
  std::cerr << "; wrote " << o.out << "\n";
  return 0;
}

}  // namespace

void AddDetectCommand(CLI::App& app, CommandRun* run) {
  auto o = std::make_shared<DetectOptions>();
  CLI::App* cmd = app.add_subcommand("detect", Describe("detect"));
  AddFrameSourceFlags(cmd, o->frames, true);
  cmd->add_option("--out", o->out, "track CSV to write (frame,t_s,marker,px,py,width_px,height_px,area_px,...)")
      ->required();
  cmd->add_option("--threshold", o->threshold, "auto, or a fixed grey level 1..255 (default auto)");
  cmd->add_option("--centroid", o->centroid, "weighted (sub-pixel, default) or binary (mean of bright pixels)");
  cmd->add_option("--min-size", o->min_size_px, "minimum marker width and height, pixels (default 5)");
  cmd->add_option("--max-markers", o->max_markers, "markers (robots) tracked at most (default 1)");
  cmd->add_option("--learn-mask", o->learn_mask_s, "learn static glare over the first SECONDS and suppress it");
  cmd->add_option("--two-led", o->two_led, "robot markers of two LEDs, main one told by 'size' or 'brightness'");
  cmd->add_flag_function(
      "--track,!--no-track", [o](std::int64_t count) { o->track = count > 0; },
      "follow markers frame to frame in windows (default for --video and --camera); --no-track searches every "
      "frame whole (default for --images)");
  cmd->callback([o, run] { *run = [o] { return RunDetect(*o); }; });
}

}  // namespace navcal::tools
