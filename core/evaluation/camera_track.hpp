#pragma once

#include <cstdint>
#include <vector>

#include "core/calibration/floor_calibration.hpp"
#include "core/detection/marker_detector.hpp"
#include "core/detection/marker_tracker.hpp"
#include "core/evaluation/trajectory.hpp"
#include "core/io/frame_source.hpp"

namespace navcal::core {

/// How a video becomes a floor track: the detector and tracker settings.
struct CameraTrackConfig {
  MarkerDetectorConfig detector;
  MarkerTrackerConfig tracker;
  /// Two-LED markers: the angle of the second LED's offset from the main one in the robot frame
  /// (x forward, y left), radians; subtracted from the floor direction main -> other to give the
  /// robot's heading. 0: the second LED straight ahead of the main one.
  double pair_heading_offset_rad = 0.0;
  /// Throws InputError naming the first bad field of the detector or tracker and its value (the
  /// tracker also checks both when it is built).
  void Validate() const;
};

/// One detection of the robot's marker, in the image and on the floor.
struct TrackPoint {
  std::int64_t frame = 0;
  double t_s = 0.0;
  Marker marker;
  Eigen::Vector2d point_in_floor_m;
  bool extrapolated = false;                        ///< outside the hull of the reference pixels
  std::optional<Eigen::Vector2d> other_in_floor_m;  ///< two-LED markers: the other LED on the floor, metres
  /// Two-LED markers: atan2 of (other - main) on the floor minus pair_heading_offset_rad, radians
  /// (counter-clockwise from the floor x axis); measured in this frame, never filled in.
  std::optional<double> heading_rad;
};

/// Everything the camera saw of one tracker id: a piece of some robot's path between a lock and a
/// loss. Which robot it is, is decided by its motion (core/evaluation/robot_association.hpp).
struct Tracklet {
  int track_id = 0;  ///< the tracker's id, 1-based
  /// Host time, floor metres. With a heading when a two-LED pair was seen in any of its frames: the
  /// points without one take it interpolated along the shorter arc between the nearest measured
  /// ones (held before the first and after the last); TrackPoint::heading_rad tells them apart.
  Trajectory track;
  std::vector<TrackPoint> points;  ///< one per detected frame, with pixels
};

/// The camera's absolute track of one robot, with what it took to get it.
struct CameraTrack {
  Trajectory track;                ///< host time, floor metres; heading as Tracklet::track (none for one LED)
  std::vector<TrackPoint> points;  ///< the same, one per detected frame, with pixels
  /// Every tracker id, in order of first appearance (`track` and `points` are the first one's).
  std::vector<Tracklet> tracklets;
  std::vector<TrackEvent> events;   ///< locks and losses
  std::int64_t frames = 0;          ///< frames read
  std::int64_t corrupt_frames = 0;  ///< frames the source could not decode
  std::int64_t extrapolated = 0;    ///< detections outside the calibrated hull
};

/// The floor tracks from the tracker's output, frame by frame: every marker's pixel (and a two-LED
/// marker's other LED) is mapped to the floor and kept in its tracker id's tracklet; the robot of a
/// single-robot run is the first track the tracker locks (id 1 in a run that starts with it). What
/// CameraTracker does after detecting, and all that a recording's stored detections need.
class CameraTrackAssembler {
 public:
  CameraTrackAssembler(const FloorModel& model, std::vector<Eigen::Vector2d> hull_px,
                       double pair_heading_offset_rad = 0.0);
  /// Takes the tracker's output for one frame; returns the robot's point when it was seen.
  std::optional<TrackPoint> Add(std::int64_t frame, double t_s, const TrackingResult& tracked);
  /// Everything so far as a track (times must increase; repeated times are dropped).
  CameraTrack Finish();

 private:
  FloorModel model_;
  std::vector<Eigen::Vector2d> hull_px_;
  double pair_heading_offset_rad_ = 0.0;
  CameraTrack result_;
  std::optional<int> robot_id_;
  std::vector<int> tracklet_ids_;  // result_.tracklets[i].track_id, for the lookup
};

/// Reads every frame of `source`, tracks the marker (track id 1: the first one locked) and maps
/// its pixel to the floor. The same code serves a recording, a video and a live camera.
class CameraTracker {
 public:
  CameraTracker(const FloorModel& model, std::vector<Eigen::Vector2d> hull_px, const CameraTrackConfig& config);
  /// Processes one frame; returns the robot's point when it was seen.
  std::optional<TrackPoint> Process(const Frame& frame);
  /// The tracker's output for the last frame processed (what a recording's detections keep).
  const TrackingResult& last() const { return last_; }
  /// Everything so far as a track (times must increase; repeated times are dropped).
  CameraTrack Finish();

 private:
  MarkerTracker tracker_;
  TrackingResult last_;
  CameraTrackAssembler assembler_;
};

/// The camera track of stored tracker output (a recording's detections), frame by frame through a
/// CameraTrackAssembler: the same track, to the last bit, as the CameraTracker that produced it,
/// when the model and hull are the same.
CameraTrack ReplayCameraTrack(const std::vector<TrackedFrame>& frames, const FloorModel& model,
                              const std::vector<Eigen::Vector2d>& hull_px, double pair_heading_offset_rad = 0.0);

/// Runs a CameraTracker over a whole source.
CameraTrack MeasureCameraTrack(FrameSource& source, const FloorModel& model,
                               const std::vector<Eigen::Vector2d>& hull_px, const CameraTrackConfig& config);

}  // namespace navcal::core
