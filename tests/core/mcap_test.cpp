#include <cmath>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "core/trajectory/mcap_trajectory.hpp"
#include "core/trajectory/trajectory_file.hpp"
#include "core/trajectory/tum_format.hpp"
#include "tests/core/bag_builder.hpp"
#include "tests/tools/temp_root.hpp"

namespace navcal::core {
namespace {

std::string TempMcap(const std::string& name, const std::string& bytes) {
  static const auto dir = test::FreshProcessDir("navcal_mcap_test");
  const auto path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

std::string Odometry(double t, double x, double y, double yaw) {
  test::Cdr m;
  m.Header(t, "odom").Str("base_link").Pose(x, y, 0.0, 0.0, 0.0, std::sin(yaw / 2), std::cos(yaw / 2));
  for (int i = 0; i < 36; ++i) m.F64(0.0);      // pose covariance
  for (int i = 0; i < 6 + 36; ++i) m.F64(0.0);  // twist and its covariance
  return m.bytes();
}

/// A bag with /odom (Odometry), /pose (PoseWithCovarianceStamped) and /tf (two transforms a
/// message), 50 samples at 10 Hz, the messages of each kind in the same order.
std::string ThreeTopicBag(const std::string& compression, bool chunked) {
  test::Bag bag;
  bag.Schema(1, "nav_msgs/msg/Odometry");
  bag.Schema(2, "geometry_msgs/msg/PoseWithCovarianceStamped");
  bag.Schema(3, "tf2_msgs/msg/TFMessage");
  bag.Channel(0, 1, "/odom");
  bag.Channel(1, 2, "/pose");
  bag.Channel(2, 3, "/tf");
  for (int k = 0; k < 50; ++k) {
    if (chunked && k % 20 == 0) bag.BeginChunk();
    const double t = 100.0 + 0.1 * k;
    const auto ns = static_cast<std::uint64_t>(std::llround(t * 1e9));
    bag.Message(0, ns, Odometry(t, 0.01 * k, 0.002 * k, 0.001 * k));
    test::Cdr pose;
    pose.Header(t, "map").Pose(1.0 + 0.01 * k, -0.5, 0.0, 0.0, 0.0, 0.0, 1.0);
    for (int i = 0; i < 36; ++i) pose.F64(0.0);
    bag.Message(1, ns, pose.bytes());
    test::Cdr tf;
    tf.U32(2);
    tf.Header(t, "map").Str("odom").Pose(0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    tf.Header(t, "odom").Str("base_link").Pose(0.02 * k, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0);
    bag.Message(2, ns, tf.bytes());
    if (chunked && (k % 20 == 19 || k == 49)) bag.EndChunk(compression);
  }
  return bag.Finish();
}

TEST(Mcap, ReadsOdometryPoseAndTfFromPlainAndCompressedChunks) {
  for (const auto& [compression, chunked] :
       std::vector<std::pair<std::string, bool>>{{"", false}, {"", true}, {"zstd", true}, {"lz4", true}}) {
    SCOPED_TRACE("compression '" + compression + "'" + (chunked ? " chunked" : ""));
    const std::string bytes = ThreeTopicBag(compression, chunked);
    const auto odom = ReadMcapTrajectory(bytes, "bag.mcap", {"/odom", "", ""});
    ASSERT_EQ(odom.size(), 50u);
    EXPECT_TRUE(odom.has_orientation);
    // Values written as float64 and stamps as integer nanoseconds come back to rounding.
    EXPECT_NEAR(odom.poses[7].t_s, 100.7, 1e-9);
    EXPECT_DOUBLE_EQ(odom.poses[7].position_m.x(), 0.07);
    EXPECT_NEAR(YawOf(odom.poses[7].orientation), 0.007, 1e-12);
    const auto pose = ReadMcapTrajectory(bytes, "bag.mcap", {"/pose", "", ""});
    EXPECT_DOUBLE_EQ(pose.poses[3].position_m.x(), 1.03);
    EXPECT_FALSE(pose.has_orientation);  // identity everywhere: no heading
    const auto tf = ReadMcapTrajectory(bytes, "bag.mcap", {"/tf", "odom", "base_link"});
    ASSERT_EQ(tf.size(), 50u);
    EXPECT_DOUBLE_EQ(tf.poses[10].position_m.x(), 0.2);
  }
}

TEST(Mcap, AmbiguousSelectionsNameTheChoices) {
  const std::string bytes = ThreeTopicBag("zstd", true);
  const auto message = [&](const McapSelection& s) {
    try {
      ReadMcapTrajectory(bytes, "bag.mcap", s);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message({}).find("/odom, /pose, /tf"), std::string::npos) << message({});
  EXPECT_NE(message({"/tf", "", ""}).find("map -> odom, odom -> base_link"), std::string::npos);
  EXPECT_NE(message({"/nope", "", ""}).find("no CDR pose topic '/nope'"), std::string::npos);
}

TEST(Mcap, TruncatedAndCorruptBagsGiveOneClearError) {
  const std::string bytes = ThreeTopicBag("zstd", true);
  for (const std::size_t keep :
       {bytes.size() - 1, bytes.size() - 8, bytes.size() / 2, std::size_t{20}, std::size_t{3}}) {
    try {
      ReadMcapTrajectory(bytes.substr(0, keep), "cut.mcap", {"/odom", "", ""});
      FAIL() << keep << " bytes accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("cut.mcap: ", 0), 0u) << what;
      EXPECT_TRUE(what.find("truncated") != std::string::npos || what.find("not an MCAP") != std::string::npos) << what;
    }
  }
  // An unknown compression is named.
  std::string odd = bytes;
  odd.replace(odd.find("zstd"), 4, "zsxd");
  try {
    ReadMcapTrajectory(odd, "odd.mcap", {"/odom", "", ""});
    FAIL() << "zsxd accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'zsxd' is not supported"), std::string::npos) << e.what();
  }
  // A flipped byte in an uncompressed chunk that carries a CRC (navcal's writer sets it).
  PoseTrack track;
  track.has_orientation = true;
  for (int k = 0; k < 20; ++k) track.poses.push_back(PlanarPose(k * 0.1, 0.1 * k, 0.0, 0.01 * k));
  McapWriterConfig plain;
  plain.compression = "";
  std::string bag = FormatMcapTrajectory(track, "/p", "floor", plain);
  bag[bag.size() / 2] = static_cast<char>(bag[bag.size() / 2] ^ 0x5A);
  try {
    ReadMcapTrajectory(bag, "crc.mcap", {});
    FAIL() << "a corrupt chunk was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("CRC mismatch"), std::string::npos) << e.what();
  }
}

TEST(Mcap, ConvertTumToMcapAndBackIsExact) {
  // Times near 1000 s: a double holds them to 1e-13 s, far below the 1 ns of an MCAP stamp.
  std::string tum = "# from another tool\n";
  for (int k = 0; k < 40; ++k) {
    const double yaw = 0.05 * k - 1.0;
    char line[256];
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f 0 0 %.9f %.9f\n", 1000.0 + 0.04 * k, 0.1 * k, -0.03 * k,
                  0.001 * k, std::sin(yaw / 2), std::cos(yaw / 2));
    tum += line;
  }
  const PoseTrack in = ReadPoseTrack(TempMcap("in.tum", tum));
  for (const std::string compression : {"", "zstd", "lz4"}) {
    McapWriterConfig config;
    config.compression = compression;
    config.chunk_bytes = 1000;  // several chunks
    const std::string bag = FormatMcapTrajectory(in, "/navcal/pose", "floor", config);
    const PoseTrack via_bag = ReadPoseTrack(TempMcap("mid.mcap", bag));
    const PoseTrack back = ReadPoseTrack(TempMcap("out.tum", FormatTum(via_bag)));
    ASSERT_EQ(back.size(), in.size());
    for (std::size_t i = 0; i < in.size(); ++i) {
      EXPECT_NEAR(back.poses[i].t_s, in.poses[i].t_s, 1e-9);
      EXPECT_NEAR((back.poses[i].position_m - in.poses[i].position_m).norm(), 0.0, 1e-9);
      EXPECT_NEAR(back.poses[i].orientation.angularDistance(in.poses[i].orientation), 0.0, 1e-9);
    }
  }
}

TEST(Mcap, HeadinglessTrackStaysHeadlessThroughABag) {
  PoseTrack track;
  track.has_orientation = false;
  for (int k = 0; k < 5; ++k) track.poses.push_back(PlanarPose(k * 0.5, 0.1 * k, 0.0, 0.0));
  const PoseTrack back = ReadMcapTrajectory(FormatMcapTrajectory(track, "/cam", "floor"), "cam.mcap", {});
  EXPECT_FALSE(back.has_orientation);
  EXPECT_NE(back.note.find("no heading"), std::string::npos) << back.note;
}

}  // namespace
}  // namespace navcal::core
