#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "core/detection/marker_detector.hpp"

namespace navcal::core {

/// Which LED of a two-LED robot marker is the main one (its position is the robot's position).
enum class LedPairKey {
  kSize,        ///< the LED with more pixels above the threshold is the main one
  kBrightness,  ///< the LED with the larger flux (summed brightness above background) is the main one
};

/// A robot marker made of two LEDs: the main LED gives the position, the direction from the main
/// LED to the other one gives the heading.
struct LedPairConfig {
  bool enabled = false;                ///< false: every LED is a marker of its own
  LedPairKey key = LedPairKey::kSize;  ///< how the main LED is told from the other one
  double min_distance_px = 6.0;        ///< centres closer than this are not a pair
  double max_distance_px = 60.0;       ///< centres farther apart than this are not a pair; typical 2..4 LED radii apart
};

/// Parameters of the marker tracker.
struct MarkerTrackerConfig {
  int max_markers = 1;  ///< tracks kept at most (robots in view); a full-frame search runs while fewer are locked
  int search_radius_px =
      24;  ///< tracking window: half size around the predicted position, beyond the marker's own size
  double coast_growth_px = 4.0;  ///< the window and the gate grow by this much per frame without a detection
  double gate_px = 20.0;         ///< a detection farther than this from a track's prediction is not that track
  int max_coast_frames = 25;     ///< a track not seen for more frames than this is lost (25 = 1 s at 25 Hz)
  int full_search_every_frames =
      0;               ///< also search the whole frame every N frames for new markers; 0 = never when all are locked
  LedPairConfig pair;  ///< two-LED robot markers

  /// Checks every field; returns a message naming the first bad field, or nullopt.
  std::optional<std::string> Validate() const;
};

/// One tracked marker in one frame.
struct TrackedMarker {
  int id = 0;  ///< stable track id, 1-based, never reused in a run
  Marker led;  ///< the (main) LED: px, py, size, area, peak
  std::optional<double>
      heading_rad;  ///< two-LED markers: atan2(dy, dx) from main to other LED, image frame (x right, y down)
};

/// A track starts (lock) or ends (loss).
struct TrackEvent {
  enum class Kind { kLock, kLoss };
  Kind kind = Kind::kLock;
  int id = 0;
  std::int64_t frame = 0;  ///< frame of the event (for a loss: the frame at which it was declared)
  double t_s = 0.0;
  double px = 0.0;  ///< where the track was locked / last seen
  double py = 0.0;
};

/// What the tracker found in one frame.
struct TrackingResult {
  std::vector<TrackedMarker> markers;  ///< markers seen in this frame (coasting tracks are not listed)
  std::vector<TrackEvent> events;      ///< locks and losses declared in this frame
  bool full_frame_search = false;      ///< true when the whole frame was searched
};

/// Tracks up to N markers: once locked, each is searched in a window around its constant-velocity
/// prediction; a track that is missed coasts on its prediction with a growing window, and the whole
/// frame is searched until it is found again or lost. Detections go to tracks by nearest
/// prediction (greedy over all pairs, closest first), so ids survive markers passing near each other.
class MarkerTracker {
 public:
  /// Throws InputError if either config is invalid.
  explicit MarkerTracker(MarkerDetectorConfig detector = {}, MarkerTrackerConfig tracker = {});

  /// Processes one grey frame (CV_8UC1) with its index and time.
  TrackingResult Process(const cv::Mat& grey, std::int64_t frame, double t_s);

  /// Tracks currently held (seen or coasting).
  int tracks() const { return static_cast<int>(tracks_.size()); }
  MarkerDetector& detector() { return detector_; }
  const MarkerTrackerConfig& config() const { return config_; }

 private:
  struct Track {
    int id = 0;
    double px = 0.0;
    double py = 0.0;
    double vx = 0.0;  // pixels per frame
    double vy = 0.0;
    std::int64_t last_frame = 0;
    int missed = 0;
    int extent_px = 0;  // larger of the last width and height
  };
  struct Unit {  // one candidate marker: an LED or an LED pair
    Marker led;
    std::optional<double> heading_rad;
  };
  std::vector<Unit> MakeUnits(const std::vector<Marker>& leds) const;

  MarkerDetector detector_;
  MarkerTrackerConfig config_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  std::int64_t frames_since_full_ = 0;
};

/// Pairs LEDs into two-LED robot markers (see LedPairConfig). Unpaired LEDs come back alone,
/// without a heading. Exposed for tests and for callers that detect without tracking.
std::vector<TrackedMarker> PairLeds(const std::vector<Marker>& leds, const LedPairConfig& config);

}  // namespace navcal::core
