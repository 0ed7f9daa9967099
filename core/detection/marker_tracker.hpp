#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <tuple>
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

  /// Throws InputError naming the first bad field and its value (checked only when enabled).
  void Validate() const;
};

/// Parameters of the marker tracker. Every motion figure is per second, so that dropped frames and
/// irregular frame times change nothing but the time step.
struct MarkerTrackerConfig {
  int max_markers = 1;  ///< tracks kept at most (robots in view); a full-frame search runs while fewer are locked
  /// Tracking window: half size around the prediction beyond the marker's own size, at most (a new
  /// track's, and that of a track whose recent misses reach a third of it)...
  int search_radius_px = 24;
  /// ...and at least (or search_radius_px if smaller): a steady track's is three times its largest
  /// recent miss (detection - prediction).
  int min_search_radius_px = 4;
  double gate_px = 20.0;             ///< a detection this close to a track's prediction is that track
  double coast_growth_px_s = 100.0;  ///< window and gate grow by this much per second since the track was seen
  double max_speed_px_s =
      2000.0;  ///< re-acquisition: a track may have moved this fast while unseen (0 = any distance is plausible)
  double max_coast_s = 1.0;  ///< a track unseen for longer than this is lost (occlusion)
  int full_search_every_frames =
      0;               ///< also search the whole frame every N frames (1 = every frame); 0 = never when all are locked
  LedPairConfig pair;  ///< two-LED robot markers

  /// Throws InputError naming the first bad field and its value.
  void Validate() const;
};

/// `config` for frames without time continuity (image files): every frame is searched whole and a
/// marker may reappear anywhere (ids follow the nearest marker where there are several).
MarkerTrackerConfig ForIndependentFrames(MarkerTrackerConfig config);

/// One tracked marker in one frame.
struct TrackedMarker {
  int id = 0;  ///< stable track id, 1-based, never reused in a run
  Marker led;  ///< the (main) LED: px, py, size, area, peak
  std::optional<double>
      heading_rad;  ///< two-LED markers: atan2(dy, dx) from main to other LED, image frame (x right, y down)
  std::optional<Marker> other_led;  ///< two-LED markers: the paired LED (its centroid maps the floor heading)
};

/// A track starts (lock) or ends (loss), and why.
struct TrackEvent {
  enum class Kind { kLock, kLoss };
  enum class Reason {
    kNewMarker,  ///< lock: a detection that no track explains, with a free track
    kJump,       ///< loss and lock in one frame: the marker reappeared farther than it can have moved
    kOcclusion,  ///< loss: unseen for longer than max_coast_s
  };
  Kind kind = Kind::kLock;
  Reason reason = Reason::kNewMarker;
  int id = 0;
  std::int64_t frame = 0;  ///< frame of the event (for a loss: the frame at which it was declared)
  double t_s = 0.0;
  double px = 0.0;  ///< where the track was locked / last seen
  double py = 0.0;
};

/// "new marker", "jump" or "occlusion".
const char* ReasonName(TrackEvent::Reason reason);

/// What the tracker found in one frame.
struct TrackingResult {
  std::vector<TrackedMarker> markers;  ///< markers seen in this frame (coasting tracks are not listed)
  std::vector<TrackEvent> events;      ///< locks and losses declared in this frame
  int reacquired = 0;                  ///< tracks found again this frame away from their prediction
  bool full_frame_search = false;      ///< true when the whole frame was searched
};

/// The tracker's output for one frame, with the frame: what a recording's detections.csv and
/// track_events.csv keep, so that the camera track can be made again without re-detecting.
struct TrackedFrame {
  std::int64_t frame = 0;  ///< frame index, as in frames.csv
  double t_s = 0.0;        ///< frame time, seconds
  TrackingResult tracked;  ///< markers in the tracker's order, locks and losses
};

/// Tracks up to N markers: once locked, each is searched in a window around its constant-velocity
/// prediction (from frame times); a window that finds nothing sends the same frame to a full-frame
/// search. Detections go to tracks by nearest prediction within the gate (greedy over all pairs,
/// closest first), so ids survive markers passing near each other. A detection no track explains
/// re-acquires an unseen track when the distance is plausible for the time it was unseen, or ends
/// it and starts a new track at once when it is not: a visible marker is never left out of a frame.
class MarkerTracker {
 public:
  /// Throws InputError if either config is invalid.
  explicit MarkerTracker(MarkerDetectorConfig detector = {}, MarkerTrackerConfig tracker = {});

  /// Processes one grey frame (CV_8UC1) with its index and time (seconds, increasing).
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
    double vx_px_s = 0.0;
    double vy_px_s = 0.0;
    double last_t_s = 0.0;    // time of the last sighting
    double interval_s = 0.0;  // time between the last two sightings: one frame interval while tracking
    bool seen_last_frame = true;
    int extent_px = 0;     // larger of the last width and height
    double miss_px = 0.0;  // largest recent distance of a detection from its prediction (fading, kMissMemoryS)
  };
  // One candidate marker: an LED or an LED pair, pointing into leds_ or paired_ (no copies).
  struct Unit {
    const Marker* led = nullptr;          // the (main) LED
    const TrackedMarker* pair = nullptr;  // the pair it belongs to; nullptr when LEDs are not paired
    double px = 0.0;                      // led's centre, side by side for the gate pass
    double py = 0.0;
    void AddTo(std::vector<TrackedMarker>& markers, int id) const;  // appends it as track `id`
  };
  struct Prediction {
    double px, py, gate, unseen_s, growth_px;
    bool reacquired = false;  // matched away from the prediction (re-acquisition)
  };
  void MakeUnits(const std::vector<Marker>& leds, std::vector<Unit>& units);

  MarkerDetector detector_;
  MarkerTrackerConfig config_;
  std::vector<Track> tracks_;
  int next_id_ = 1;
  std::int64_t frames_since_full_ = 0;
  // Scratch of Process, kept so that a steady frame allocates only its result.
  std::vector<Prediction> predicted_;
  std::vector<Marker> leds_;
  std::vector<TrackedMarker> paired_;
  std::vector<Unit> units_;
  std::vector<int> unit_of_track_;
  std::vector<std::uint8_t> unit_taken_;  // bytes, not bits: read and set once per pair
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs_;
  std::vector<std::size_t> units_by_x_;  // unit indices by column
  DetectionResult window_;
};

/// Pairs LEDs into two-LED robot markers (see LedPairConfig). Unpaired LEDs come back alone,
/// without a heading. Exposed for tests and for callers that detect without tracking.
std::vector<TrackedMarker> PairLeds(const std::vector<Marker>& leds, const LedPairConfig& config);

}  // namespace navcal::core
