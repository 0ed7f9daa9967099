#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/base/pose2.hpp"
#include "core/trajectory/pose_track.hpp"

namespace navcal::core {

/// One timed planar pose. `theta_rad` is meaningful only when the trajectory has a heading.
struct TimedPose {
  double t_s = 0.0;        ///< seconds (host clock for recordings)
  double x_m = 0.0;        ///< metres
  double y_m = 0.0;        ///< metres
  double theta_rad = 0.0;  ///< radians, counter-clockwise from the x axis
  Pose2 pose() const { return {x_m, y_m, theta_rad}; }
  Eigen::Vector2d position() const { return {x_m, y_m}; }
};

/// A timed 2-D path: positions, optionally headings, strictly increasing times.
/// Interpolation is linear in position and along the shorter arc in heading; a query inside a
/// gap longer than `max_gap_s` (missed detections) or outside the time span gives nullopt, so a
/// sample is never silently associated with a far-away frame.
class Trajectory {
 public:
  Trajectory() = default;
  /// Throws std::invalid_argument unless times are finite and strictly increasing.
  Trajectory(std::vector<TimedPose> poses, bool has_heading);

  const std::vector<TimedPose>& poses() const { return poses_; }
  bool has_heading() const { return has_heading_; }
  std::size_t size() const { return poses_.size(); }
  bool empty() const { return poses_.empty(); }
  double StartTime() const { return poses_.front().t_s; }
  double EndTime() const { return poses_.back().t_s; }

  /// Position at time t (linear interpolation between the neighbouring samples).
  std::optional<Eigen::Vector2d> PositionAt(double t_s, double max_gap_s = 1e9) const;
  /// Heading at time t, interpolated along the shorter arc; nullopt without heading.
  std::optional<double> HeadingAt(double t_s, double max_gap_s = 1e9) const;
  /// Position and heading (heading 0 without heading).
  std::optional<Pose2> PoseAt(double t_s, double max_gap_s = 1e9) const;

  /// Centred moving average over +-window_s/2 (positions; headings averaged unwrapped). On
  /// straight or uniformly curved motion at constant speed it does not shift the path in time;
  /// on a curve of radius R it pulls the path inward by about (v w)^2 / (24 R). window_s <= 0
  /// returns the trajectory unchanged.
  Trajectory Smoothed(double window_s) const;
  /// A copy whose heading is the direction of motion (central differences over +-half_window_s),
  /// for tracks with one marker. Where the speed is below `min_speed_m_s` the previous heading is
  /// held. Valid for a robot that drives forward without side slip.
  Trajectory WithMotionHeading(double half_window_s = 0.1, double min_speed_m_s = 0.02) const;
  /// The heading unwrapped to a continuous function (one value per sample).
  std::vector<double> UnwrappedHeadings() const;

 private:
  /// Index i with t_i <= t < t_{i+1} (or the last pair), nullopt outside or in a long gap.
  std::optional<std::size_t> Bracket(double t_s, double max_gap_s) const;

  std::vector<TimedPose> poses_;
  bool has_heading_ = false;
};

/// The trajectory as 3-D poses (z = 0, rotations about z; identity without heading).
PoseTrack ToPoseTrack(const Trajectory& trajectory);
/// x, y and the yaw of a track (z dropped); a heading only when the track has orientations.
/// Throws InputError naming the track's file when its times are not strictly increasing.
Trajectory PlanarTrajectory(const PoseTrack& track);

}  // namespace navcal::core
