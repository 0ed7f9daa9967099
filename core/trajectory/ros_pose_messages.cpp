#include "core/trajectory/ros_pose_messages.hpp"

#include <cmath>

#include "core/base/error.hpp"
#include "core/trajectory/cdr.hpp"

namespace navcal::core {

namespace {

struct Header {
  double t_s = 0.0;
  std::string frame_id;
};

Header ReadHeader(CdrReader& in) {
  Header h;
  const std::int32_t sec = in.Int32();
  const std::uint32_t nanosec = in.Uint32();
  h.t_s = static_cast<double>(sec) + static_cast<double>(nanosec) * 1e-9;
  h.frame_id = in.String();
  return h;
}

/// geometry_msgs/Pose and geometry_msgs/Transform share the layout: 3 float64, then x y z w.
void ReadPose(CdrReader& in, TimedPose3& p) {
  p.position_m.x() = in.Float64();
  p.position_m.y() = in.Float64();
  p.position_m.z() = in.Float64();
  const double x = in.Float64(), y = in.Float64(), z = in.Float64(), w = in.Float64();
  p.orientation = Eigen::Quaterniond(w, x, y, z);
}

}  // namespace

std::optional<RosPoseType> RosPoseTypeOf(const std::string& name) {
  if (name == "nav_msgs/msg/Odometry") return RosPoseType::kOdometry;
  if (name == "geometry_msgs/msg/PoseStamped") return RosPoseType::kPoseStamped;
  if (name == "geometry_msgs/msg/PoseWithCovarianceStamped") return RosPoseType::kPoseWithCovarianceStamped;
  if (name == "tf2_msgs/msg/TFMessage") return RosPoseType::kTfMessage;
  return std::nullopt;
}

std::vector<RosPose> DecodeRosPoses(RosPoseType type, std::string_view cdr, const std::string& what) {
  CdrReader in(cdr, what);
  std::vector<RosPose> out;
  if (type == RosPoseType::kTfMessage) {
    const std::uint32_t n = in.Uint32();
    // Each transform takes at least 68 bytes: a count beyond the payload is corrupt, not a loop.
    if (n > cdr.size() / 68 + 1) throw InputError(what + ": TFMessage claims " + std::to_string(n) + " transforms");
    for (std::uint32_t i = 0; i < n; ++i) {
      RosPose r;
      const Header h = ReadHeader(in);
      r.pose.t_s = h.t_s;
      r.frame_id = h.frame_id;
      r.child_frame_id = in.String();
      ReadPose(in, r.pose);
      out.push_back(std::move(r));
    }
    return out;
  }
  RosPose r;
  const Header h = ReadHeader(in);
  r.pose.t_s = h.t_s;
  r.frame_id = h.frame_id;
  if (type == RosPoseType::kOdometry) r.child_frame_id = in.String();
  ReadPose(in, r.pose);  // the covariance and twist that may follow are not needed
  out.push_back(std::move(r));
  return out;
}

std::pair<std::int32_t, std::uint32_t> RosStamp(double t_s) {
  double sec = std::floor(t_s);
  double nsec = std::round((t_s - sec) * 1e9);
  if (nsec >= 1e9) sec += 1.0, nsec -= 1e9;
  return {static_cast<std::int32_t>(sec), static_cast<std::uint32_t>(nsec)};
}

std::string EncodePoseStamped(const TimedPose3& p, const std::string& frame_id) {
  CdrWriter out;
  const auto [sec, nanosec] = RosStamp(p.t_s);
  out.Int32(sec);
  out.Uint32(nanosec);
  out.String(frame_id);
  out.Float64(p.position_m.x());
  out.Float64(p.position_m.y());
  out.Float64(p.position_m.z());
  out.Float64(p.orientation.x());
  out.Float64(p.orientation.y());
  out.Float64(p.orientation.z());
  out.Float64(p.orientation.w());
  return out.bytes();
}

const char* const kPoseStampedSchema =
    "# A Pose with reference coordinate frame and timestamp\n"
    "\n"
    "std_msgs/Header header\n"
    "Pose pose\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Pose\n"
    "# A representation of pose in free space, composed of position and orientation.\n"
    "\n"
    "Point position\n"
    "Quaternion orientation\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Point\n"
    "# This contains the position of a point in free space\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n"
    "\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Quaternion\n"
    "# This represents an orientation in free space in quaternion form.\n"
    "\n"
    "float64 x 0\n"
    "float64 y 0\n"
    "float64 z 0\n"
    "float64 w 1\n"
    "\n"
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "# Standard metadata for higher-level stamped data types.\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "\n"
    "================================================================================\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n";

}  // namespace navcal::core
