#include "sim/robot/robot_group.hpp"

#include <cmath>
#include <map>
#include <memory>
#include <set>

#include <gtest/gtest.h>

#include "core/telemetry/telemetry_protocol.hpp"
#include "sim/base/random.hpp"
#include "sim/robot/drivers.hpp"

namespace navcal::sim {
namespace {

std::unique_ptr<Driver> Straight(double v_m_s, double duration_s) {
  return std::make_unique<ScriptedDriver>(std::vector<ScriptSegment>{{v_m_s, 0.0, duration_s}});
}

void StepFor(RobotGroup& group, double duration_s) {
  const auto steps = std::llround(duration_s / 0.001);
  for (long long i = 0; i < steps; ++i) group.Step();
}

// A group of one robot is the robot alone, bit for bit, on its own link or on a shared one: the
// same b2World (ground, then chassis), the same steps, the same streams (robot 0 keeps the
// scenario's seed).
TEST(RobotGroup, OneRobotIsTheRobotAloneBitForBit) {
  RobotConfig config;
  const core::Pose2 start{0.5, 0.6, 0.3};
  RobotSimulation alone(config, 11, start);
  alone.SetDriver(std::make_unique<ScriptedDriver>(std::vector<ScriptSegment>{{0.3, 0.4, 3.0}, {0.2, -1.0, 2.0}}));
  alone.Run(5.0);
  const auto alone_lines = alone.TakeArrivedLines();
  for (const bool shared : {false, true}) {
    RobotGroup group({{config, start}}, 11, shared);
    group.robot(0).SetDriver(
        std::make_unique<ScriptedDriver>(std::vector<ScriptSegment>{{0.3, 0.4, 3.0}, {0.2, -1.0, 2.0}}));
    StepFor(group, 5.0);
    const auto& a = alone.truth();
    const auto& b = group.robot(0).truth();
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
      ASSERT_EQ(a[i].true_pose.x_m, b[i].true_pose.x_m) << "sample " << i << (shared ? " shared" : "");
      ASSERT_EQ(a[i].true_pose.y_m, b[i].true_pose.y_m) << "sample " << i;
      ASSERT_EQ(a[i].true_pose.theta_rad, b[i].true_pose.theta_rad) << "sample " << i;
      ASSERT_EQ(a[i].counts, b[i].counts) << "sample " << i;
    }
    const auto lines = group.TakeArrivedLines();
    ASSERT_EQ(lines.size(), alone_lines.size());
    for (std::size_t i = 0; i < lines.size(); ++i) {
      EXPECT_EQ(lines[i].text, alone_lines[i].text);
      EXPECT_EQ(lines[i].host_time_s, alone_lines[i].host_time_s);
    }
  }
}

// Robot k's streams derive from RobotSeed(seed, k): two identical robots standing still report
// different IMU noise, and robot 0 reports what a robot alone does.
TEST(RobotGroup, EachRobotHasItsOwnNoiseStreams) {
  RobotConfig config;
  config.radio.loss_probability = 0.0;
  config.radio.corrupt_probability = 0.0;
  RobotConfig second = config;
  second.telemetry.robot_id = 2;
  RobotGroup group({{config, {0.5, 0.5, 0.0}}, {second, {1.5, 1.0, 0.0}}}, 5, false);
  StepFor(group, 1.0);
  std::map<int, std::vector<std::int64_t>> gyro;
  for (const auto& line : group.TakeArrivedLines()) {
    const auto parsed = core::ParseTelemetryLine(line.text);
    ASSERT_TRUE(parsed.sample) << line.text;
    gyro[parsed.sample->robot_id].push_back(parsed.sample->gyro_z_urad_s);
  }
  ASSERT_EQ(gyro.size(), 2u);
  ASSERT_GT(gyro[1].size(), 30u);
  ASSERT_GT(gyro[2].size(), 30u);
  const std::size_t n = std::min(gyro[1].size(), gyro[2].size());
  int same = 0;
  for (std::size_t i = 0; i < n; ++i) same += gyro[1][i] == gyro[2][i] ? 1 : 0;
  EXPECT_LT(same, static_cast<int>(n / 4)) << "the two robots' gyro noise is the same stream";
  EXPECT_EQ(RobotSeed(5, 0), 5u);
  EXPECT_NE(RobotSeed(5, 1), RobotSeed(5, 2));
  EXPECT_NE(RobotSeed(5, 1), 5u);

  RobotSimulation alone(config, 5, {0.5, 0.5, 0.0});
  alone.Run(1.0);
  std::vector<std::int64_t> alone_gyro;
  for (const auto& line : alone.TakeArrivedLines())
    alone_gyro.push_back(core::ParseTelemetryLine(line.text).sample->gyro_z_urad_s);
  EXPECT_EQ(alone_gyro, gyro[1]);
}

// Robot A drives into robot B, which stands in a frictionless patch (no traction, no rolling
// resistance: nothing outside acts on either chassis there): Box2D's contact pushes B ahead, the
// boxes do not pass through each other, and the pair's momentum along x is what A brought in.
TEST(RobotGroup, RobotsCollideAndPushEachOtherConservingMomentum) {
  RobotConfig config;
  config.floor.regions.push_back({1.0, 3.0, 0.0, 1.63, 0.0, 0.0});
  RobotGroup group({{config, {0.5, 0.8, 0.0}}, {config, {1.7, 0.8, 0.0}}}, 3, false);
  group.robot(0).SetDriver(Straight(0.3, 20.0));
  const double mass = config.body.mass_kg;
  const auto momentum_x = [&] {
    return mass * (group.robot(0).world().AxleVelocity()[0] + group.robot(1).world().AxleVelocity()[0]);
  };
  std::optional<double> before;
  double min_gap = 1e9;
  bool touched = false;
  for (int i = 0; i < 8000; ++i) {
    group.Step();
    const double xa = group.robot(0).TruePose().x_m, xb = group.robot(1).TruePose().x_m;
    min_gap = std::min(min_gap, xb - xa);
    // Box2D's polygons carry a skin of 10 mm each (b2_polygonRadius): boxes touch 20 mm apart.
    touched = touched || xb - xa < config.body.length_m + 0.025;
    // In the patch, before contact: A coasts (wheels without grip), B stands still.
    if (!before && xa > 1.25) before = momentum_x();
  }
  ASSERT_TRUE(before.has_value());
  ASSERT_TRUE(touched) << "A never reached B";
  EXPECT_GT(*before, 0.3 * mass * 0.2);
  // The boxes do not pass into each other (their skins keep them ~20 mm apart).
  EXPECT_GT(min_gap, config.body.length_m);
  const double vb = group.robot(1).world().AxleVelocity()[0];
  EXPECT_GT(vb, 0.1) << "B was not pushed";
  // 1 %: float Box2D; an impulse from outside the pair (a wheel that grips, the casters) would
  // change it by tens of per cent. (At 0.3 m/s, below Box2D's restitution threshold of 1 m/s, the
  // impact is inelastic: both move on at half A's speed.)
  EXPECT_NEAR(momentum_x(), *before, 0.01 * *before);
  // Nothing flies off: no speed above what A brought in.
  EXPECT_LT(vb, 1.05 * *before / mass);
  EXPECT_NEAR(group.robot(1).TruePose().y_m, 0.8, 0.01);
}

// Two robots on fast clocks of the same rate stamp their lines at the same physics steps. On a
// shared link the lines queue behind each other (each starts when the previous one's bytes are
// out) and interleave; on per-robot links they travel side by side.
TEST(RobotGroup, SharedLinkQueuesTheRobotsLinesBehindEachOther) {
  RobotConfig config;
  config.radio = {0.005, 0.0, 0.0, 0.0, 115200.0, 4096};  // no jitter, loss or corruption
  RobotConfig second = config;
  second.telemetry.robot_id = 2;
  for (const bool shared : {true, false}) {
    RobotGroup group({{config, {0.5, 0.5, 0.0}}, {second, {1.5, 1.0, 0.0}}}, 8, shared);
    EXPECT_EQ(group.shared_link(), shared);
    StepFor(group, 2.0);
    const auto lines = group.TakeArrivedLines();
    std::set<int> ids;
    double min_gap = 1e9;
    int switches = 0, last_id = -1;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      const auto parsed = core::ParseTelemetryLine(lines[i].text);
      ASSERT_TRUE(parsed.sample);
      ids.insert(parsed.sample->robot_id);
      switches += (last_id >= 0 && parsed.sample->robot_id != last_id) ? 1 : 0;
      last_id = parsed.sample->robot_id;
      if (i == 0) continue;
      const double gap = lines[i].host_time_s - lines[i - 1].host_time_s;
      EXPECT_GE(gap, 0.0) << "lines out of arrival order";
      // The bytes of line i (with CR LF) at 10 bits each.
      min_gap = std::min(min_gap, gap / (static_cast<double>(lines[i].text.size() + 2) * 10.0 / config.radio.baud));
    }
    EXPECT_EQ(ids, (std::set<int>{1, 2}));
    EXPECT_GT(switches, 150);  // 2 s at 50 Hz each: the streams alternate
    if (shared) {
      EXPECT_GE(min_gap, 1.0 - 1e-6) << "a line arrived before the previous one's bytes were out";
      ASSERT_TRUE(group.shared_radio_stats());
      EXPECT_EQ(group.shared_radio_stats()->sent, group.robot(0).radio_stats().sent);
      EXPECT_GT(group.shared_radio_stats()->sent, 195u);
    } else {
      EXPECT_LT(min_gap, 0.01) << "per-robot links: lines stamped at the same step arrive together";
      EXPECT_FALSE(group.shared_radio_stats());
    }
  }
}

}  // namespace
}  // namespace navcal::sim
