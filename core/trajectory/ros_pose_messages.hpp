#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/trajectory/pose_track.hpp"

namespace navcal::core {

/// The ROS 2 message types navcal reads poses from.
enum class RosPoseType { kOdometry, kPoseStamped, kPoseWithCovarianceStamped, kTfMessage };

/// The type for an MCAP schema name such as "nav_msgs/msg/Odometry"; nullopt for other types.
std::optional<RosPoseType> RosPoseTypeOf(const std::string& schema_name);

/// One pose out of a message: the header stamp as its time, the header's frame and (Odometry,
/// TransformStamped) the child frame.
struct RosPose {
  TimedPose3 pose;
  std::string frame_id;
  std::string child_frame_id;
};

/// Decodes a CDR message of `type` (a TFMessage gives one pose per transform). Throws InputError
/// naming `what` when the payload is short or malformed.
std::vector<RosPose> DecodeRosPoses(RosPoseType type, std::string_view cdr, const std::string& what);

/// A geometry_msgs/msg/PoseStamped in CDR (little endian) with `frame_id`.
std::string EncodePoseStamped(const TimedPose3& pose, const std::string& frame_id);
/// The ros2msg schema text of geometry_msgs/msg/PoseStamped with its dependencies, as rosbag2
/// writes it, so that Foxglove and RViz can decode navcal's bags.
extern const char* const kPoseStampedSchema;

/// Seconds and nanoseconds of builtin_interfaces/Time for a time in seconds (nanosec in [0, 1e9)).
std::pair<std::int32_t, std::uint32_t> RosStamp(double t_s);

}  // namespace navcal::core
