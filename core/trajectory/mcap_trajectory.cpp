#include "core/trajectory/mcap_trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "core/base/error.hpp"
#include "core/trajectory/mcap_reader.hpp"
#include "core/trajectory/ros_pose_messages.hpp"

namespace navcal::core {

namespace {

std::string Join(const std::set<std::string>& items) {
  std::string out;
  for (const auto& s : items) out += (out.empty() ? "" : ", ") + s;
  return out.empty() ? "none" : out;
}

std::string Join(const std::map<std::string, RosPoseType>& items) {
  std::set<std::string> keys;
  for (const auto& [key, type] : items) keys.insert(key);
  return Join(keys);
}

}  // namespace

PoseTrack ReadMcapTrajectory(const std::string& bytes, const std::string& source, const McapSelection& selection) {
  const McapContents bag = ParseMcap(bytes, source);
  std::map<std::string, RosPoseType> pose_topics;
  for (const auto& [id, c] : bag.channels)
    if (const auto type = RosPoseTypeOf(c.schema_name); type && c.message_encoding == "cdr")
      pose_topics[c.topic] = *type;
  std::string topic = selection.topic;
  if (topic.empty()) {
    if (pose_topics.size() != 1)
      throw InputError(source + ": " + std::to_string(pose_topics.size()) +
                       " pose topics, choose one with --truth-topic/--estimate-topic/--topic: " + Join(pose_topics));
    topic = pose_topics.begin()->first;
  } else if (!pose_topics.contains(topic)) {
    throw InputError(source + ": no CDR pose topic '" + topic + "' (pose topics: " + Join(pose_topics) + ")");
  }
  bool heading = true;
  for (const auto& [id, c] : bag.channels) {
    const auto it = c.metadata.find(kMcapHeadingKey);
    if (c.topic == topic && it != c.metadata.end() && it->second == "absent") heading = false;
  }

  struct Sample {
    RosPose pose;
    std::size_t number;
  };
  std::vector<Sample> samples;
  std::set<std::string> pairs;
  for (const auto& m : bag.messages) {
    const auto c = bag.channels.find(m.channel_id);
    if (c == bag.channels.end() || c->second.topic != topic || !RosPoseTypeOf(c->second.schema_name)) continue;
    const std::string what = source + ": message " + std::to_string(m.number) + " on " + topic;
    for (auto& p : DecodeRosPoses(*RosPoseTypeOf(c->second.schema_name), m.data, what)) {
      pairs.insert(p.frame_id + " -> " + p.child_frame_id);
      samples.push_back({std::move(p), m.number});
    }
  }
  if (pose_topics.at(topic) == RosPoseType::kTfMessage) {
    const bool choose = !selection.frame.empty() || !selection.child_frame.empty();
    if (!choose && pairs.size() != 1)
      throw InputError(source + ": " + topic + " carries " + std::to_string(pairs.size()) +
                       " transforms, choose one with --frame and --child-frame: " + Join(pairs));
    std::erase_if(samples, [&](const Sample& s) {
      return (!selection.frame.empty() && s.pose.frame_id != selection.frame) ||
             (!selection.child_frame.empty() && s.pose.child_frame_id != selection.child_frame);
    });
    if (samples.empty())
      throw InputError(source + ": " + topic + " has no transform " + selection.frame + " -> " + selection.child_frame +
                       " (transforms: " + Join(pairs) + ")");
  }
  // A bag is written in arrival order; the header stamps are the times.
  std::stable_sort(samples.begin(), samples.end(),
                   [](const Sample& a, const Sample& b) { return a.pose.pose.t_s < b.pose.pose.t_s; });
  std::vector<TimedPose3> poses;
  std::vector<std::size_t> numbers;
  for (const auto& s : samples) poses.push_back(s.pose.pose), numbers.push_back(s.number);
  PoseTrack track = MakePoseTrack(std::move(poses), numbers, heading, {source, "message"}, "mcap");
  DropPlaceholderOrientations(track);
  const std::string what = "topic " + topic + (heading ? "" : ", marked as having no heading");
  track.note = what + (track.note.empty() ? "" : "; " + track.note);
  return track;
}

std::string FormatMcapTrajectory(const PoseTrack& track, const std::string& topic, const std::string& frame_id,
                                 const McapWriterConfig& config) {
  McapWriter writer(config);
  const auto schema = writer.AddSchema("geometry_msgs/msg/PoseStamped", "ros2msg", kPoseStampedSchema);
  std::map<std::string, std::string> metadata;
  if (!track.has_orientation) metadata[kMcapHeadingKey] = "absent";
  const auto channel = writer.AddChannel(schema, topic, "cdr", metadata);
  for (const auto& p : track.poses) {
    if (p.t_s < 0.0)
      throw InputError(track.source + ": MCAP log times cannot be negative (" + std::to_string(p.t_s) + " s)");
    const auto [sec, nanosec] = RosStamp(p.t_s);
    const std::uint64_t ns = static_cast<std::uint64_t>(sec) * 1000000000ull + nanosec;
    TimedPose3 q = p;
    if (!track.has_orientation) q.orientation = Eigen::Quaterniond::Identity();
    writer.AddMessage(channel, ns, ns, EncodePoseStamped(q, frame_id));
  }
  return writer.Finish();
}

}  // namespace navcal::core
