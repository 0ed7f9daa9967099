#pragma once

#include <string>

#include "core/trajectory/mcap_writer.hpp"
#include "core/trajectory/pose_track.hpp"

namespace navcal::core {

/// Which poses of a bag make the trajectory.
struct McapSelection {
  std::string topic;        ///< empty: the bag's only pose topic
  std::string frame;        ///< TFMessage: header.frame_id of the transforms (empty: the only pair)
  std::string child_frame;  ///< TFMessage: child_frame_id (empty: the only pair)
};

/// The channel metadata key navcal sets to "absent" on a trajectory without heading: a
/// PoseStamped must carry an orientation, so the identity it carries is marked a placeholder.
inline constexpr const char* kMcapHeadingKey = "navcal.heading";

/// A trajectory from an MCAP bag: CDR nav_msgs/msg/Odometry, geometry_msgs/msg/PoseStamped,
/// geometry_msgs/msg/PoseWithCovarianceStamped or tf2_msgs/msg/TFMessage on the selected topic,
/// header stamps as times, sorted by stamp. Throws InputError naming the file and listing the
/// topics (or frame pairs) to choose from when the selection is missing or ambiguous.
PoseTrack ReadMcapTrajectory(const std::string& bytes, const std::string& source, const McapSelection& selection);
/// An MCAP bag with one geometry_msgs/msg/PoseStamped channel `topic` in `frame_id`, log times
/// the stamps.
std::string FormatMcapTrajectory(const PoseTrack& track, const std::string& topic, const std::string& frame_id,
                                 const McapWriterConfig& config = {});

}  // namespace navcal::core
