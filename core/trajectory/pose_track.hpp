#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace navcal::core {

/// One timed 3-D pose as trajectory files carry it.
struct TimedPose3 {
  double t_s = 0.0;                                                 ///< seconds
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();             ///< metres, in the file's world frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< unit, world_from_body
};

/// A trajectory read from a file (TUM, KITTI, CSV or an MCAP bag): strictly increasing times,
/// orientations only when the file really has them, and what reading it had to decide.
struct PoseTrack {
  std::vector<TimedPose3> poses;
  bool has_orientation = false;        ///< false: the orientations are placeholders (identity)
  std::string source;                  ///< file name, for messages
  std::string format;                  ///< "tum", "kitti", "csv" or "mcap"
  std::size_t duplicates_dropped = 0;  ///< samples dropped for repeating the previous time stamp
  std::string note;                    ///< what reading assumed (times made up, headings absent, ...)

  std::size_t size() const { return poses.size(); }
  /// True when every z is the first one (to 1e-9 m) and every orientation is a rotation about z.
  bool IsPlanarXY() const;
};

/// Where sample k came from: a 1-based line (text files) or a message number (bags).
struct SampleOrigin {
  std::string source;  ///< file name
  std::string unit;    ///< "" for text lines ("FILE:LINE"), else e.g. "message" ("FILE: message N")
  std::string Describe(std::size_t number) const;
};

/// Builds a track from samples in file order: a sample that repeats the previous time stamp is
/// dropped (an exact duplicate line, or a different pose: the first is kept), counted, and noted
/// once; time going backwards throws InputError naming the sample; fewer than 2 samples throw.
PoseTrack MakePoseTrack(std::vector<TimedPose3> samples, const std::vector<std::size_t>& numbers, bool has_orientation,
                        const SampleOrigin& origin, const std::string& format);

/// Formats whose writers must put some quaternion on every line (TUM, PoseStamped) carry the
/// identity when there is no heading: a track whose every orientation is exactly the identity is
/// marked as having none, and its note says so.
void DropPlaceholderOrientations(PoseTrack& track);

/// The pose at `t_s`: position linear, orientation by slerp between the neighbouring samples;
/// nullopt outside the time span or between samples more than `max_gap_s` apart.
std::optional<TimedPose3> InterpolatePose(const PoseTrack& track, double t_s, double max_gap_s = 1e9);

/// The planar pose for a yaw angle: rotation about z, z = 0.
TimedPose3 PlanarPose(double t_s, double x_m, double y_m, double yaw_rad);
/// Yaw of an orientation (rotation of the body x axis about z, projected on the x-y plane), radians.
double YawOf(const Eigen::Quaterniond& orientation);

}  // namespace navcal::core
