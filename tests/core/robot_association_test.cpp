// core::AssociateTracks on synthetic ground truth: robots driven by known speed and turn-rate
// profiles, seen by a 25 Hz camera (an LED off the axle, position noise) in tracklets that the
// test cuts as a tracker would (occlusions, a crossing where both tracks are lost and relocked),
// and reporting over a radio (robot clock with offset and skew, latency with jitter, odometry with
// wheel errors, a biased noisy gyro).
#include "core/evaluation/robot_association.hpp"

#include <cmath>
#include <cstdio>
#include <functional>
#include <map>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {

struct SimRobot {
  int robot_id = 0;
  std::function<double(double)> speed_m_s;   // of the axle midpoint
  std::function<double(double)> turn_rad_s;  // heading rate
  Pose2 start;
  bool telemetry = true;
  double led_forward_m = 0.03;  // LED ahead of the axle (its course differs from the heading in turns)
  double wheel_scale = 1.002;   // odometry distance error
  double turn_scale = 0.995;    // odometry heading-rate error
  double clock_offset_s = 100.0;
  double clock_skew = 50e-6;
  double latency_s = 0.03;
};

struct Cut {
  int track_id;
  std::size_t robot;  // index into the robots
  double t0_s, t1_s;
};

struct World {
  std::vector<Tracklet> tracklets;
  std::vector<TelemetryStream> streams;
};

constexpr double kDuration = 60.0;
constexpr double kPhysicsStep = 0.002;

// Integrates every robot exactly (small steps), then samples the camera and the telemetry.
World Simulate(const std::vector<SimRobot>& robots, const std::vector<Cut>& cuts, bool two_led, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> pixel_noise(0.0, 0.0005);  // 0.5 mm on the floor
  std::normal_distribution<double> gyro_noise(0.0, 0.01);
  std::exponential_distribution<double> jitter(1.0 / 0.01);  // 10 ms mean extra radio delay
  const auto steps = static_cast<std::size_t>(kDuration / kPhysicsStep);
  World world;
  std::vector<std::vector<Pose2>> truth(robots.size()), odometry(robots.size());
  for (std::size_t r = 0; r < robots.size(); ++r) {
    Pose2 p = robots[r].start, o;
    for (std::size_t k = 0; k <= steps; ++k) {
      truth[r].push_back(p);
      odometry[r].push_back(o);
      const double t = static_cast<double>(k) * kPhysicsStep;
      const double v = robots[r].speed_m_s(t), w = robots[r].turn_rad_s(t);
      const double mid = p.theta_rad + 0.5 * w * kPhysicsStep;
      p = {p.x_m + v * kPhysicsStep * std::cos(mid), p.y_m + v * kPhysicsStep * std::sin(mid),
           p.theta_rad + w * kPhysicsStep};
      const double vo = v * robots[r].wheel_scale, wo = w * robots[r].turn_scale;
      const double mo = o.theta_rad + 0.5 * wo * kPhysicsStep;
      o = {o.x_m + vo * kPhysicsStep * std::cos(mo), o.y_m + vo * kPhysicsStep * std::sin(mo),
           o.theta_rad + wo * kPhysicsStep};
    }
  }
  auto index = [](double t) { return static_cast<std::size_t>(std::lround(t / kPhysicsStep)); };
  for (const Cut& cut : cuts) {
    const SimRobot& robot = robots[cut.robot];
    Tracklet tracklet;
    tracklet.track_id = cut.track_id;
    std::vector<TimedPose> poses;
    for (int f = static_cast<int>(std::ceil(cut.t0_s * 25.0)); f / 25.0 <= cut.t1_s; ++f) {
      const double t = f / 25.0;
      const Pose2& p = truth[cut.robot][index(t)];
      const double x = p.x_m + robot.led_forward_m * std::cos(p.theta_rad) + pixel_noise(rng);
      const double y = p.y_m + robot.led_forward_m * std::sin(p.theta_rad) + pixel_noise(rng);
      poses.push_back({t, x, y, two_led ? WrapAngle(p.theta_rad + 0.01 * pixel_noise(rng) / 0.0005) : 0.0});
    }
    tracklet.track = Trajectory(std::move(poses), two_led);
    world.tracklets.push_back(std::move(tracklet));
  }
  for (std::size_t r = 0; r < robots.size(); ++r) {
    const SimRobot& robot = robots[r];
    if (!robot.telemetry) continue;
    TelemetryStream stream;
    stream.robot_id = robot.robot_id;
    std::uint32_t seq = 0;
    for (double t = 0.0; t <= kDuration; t += 0.02) {  // 50 Hz
      const Pose2& o = odometry[r][index(t)];
      TimedSample s;
      s.sample.robot_id = robot.robot_id;
      s.sample.seq = seq++;
      s.sample.robot_time_us = std::llround((t + robot.clock_offset_s) * (1.0 + robot.clock_skew) * 1e6);
      s.sample.x_um = std::llround(o.x_m * 1e6);
      s.sample.y_um = std::llround(o.y_m * 1e6);
      s.sample.theta_urad = std::llround(WrapAngle(o.theta_rad) * 1e6);
      s.sample.gyro_z_urad_s = std::llround((robot.turn_rad_s(t) + 0.005 + gyro_noise(rng)) * 1e6);
      s.host_time_s = t + robot.latency_s + jitter(rng);
      stream.records.push_back(s);
    }
    world.streams.push_back(std::move(stream));
  }
  return world;
}

double Square(double t, double period) { return std::fmod(t, period) < 0.5 * period ? 1.0 : -1.0; }

std::vector<SimRobot> Group() {
  SimRobot r1{11,
              [](double t) { return 0.25 + 0.1 * std::sin(2 * M_PI * t / 7); },
              [](double t) { return 0.5 * std::sin(2 * M_PI * t / 11); },
              {0.3, 0.4, 0.0}};
  // Stop and go with a spin on the spot in every stop.
  SimRobot r2{12,
              [](double t) { return std::fmod(t, 6.0) < 4.0 ? 0.3 : 0.0; },
              [](double t) {
                const double phase = std::fmod(t, 6.0);
                return phase > 4.5 && phase < 5.5 ? 1.0 : 0.1;
              },
              {1.8, 0.5, 2.0}};
  r2.led_forward_m = 0.0;
  r2.clock_offset_s = 5000.0, r2.clock_skew = -80e-6, r2.latency_s = 0.06;
  SimRobot r3{13,
              [](double t) { return 0.15 + 0.1 * Square(t, 5.0); },
              [](double t) { return -0.4 * std::cos(2 * M_PI * t / 9); },
              {1.0, 1.2, -1.0}};
  r3.latency_s = 0.015;
  SimRobot r4{14, [](double) { return 0.0; }, [](double) { return 0.0; }, {0.5, 1.4, 0.3}};
  SimRobot unknown{0,
                   [](double t) { return 0.2 + 0.15 * std::sin(2 * M_PI * t / 5 + 1); },
                   [](double t) { return 0.3 * std::sin(2 * M_PI * t / 4); },
                   {1.5, 1.5, 0.0}};
  unknown.telemetry = false;
  return {r1, r2, r3, r4, unknown};
}

// Robot 11 is hidden from 20 to 21.5 s (occlusion: a new id after); 11 and 12 cross at 35 s, where
// the tracker loses both and relocks them with ids in the other order; 13 enters at 25 s; 14 stands;
// the marker of index 4 has no telemetry.
std::vector<Cut> GroupCuts() {
  return {{1, 0, 0.0, 20.0},  {2, 1, 0.0, 35.0},  {3, 3, 0.0, 60.0},  {4, 4, 0.0, 60.0},
          {5, 2, 25.0, 60.0}, {6, 0, 21.5, 35.0}, {7, 1, 35.2, 60.0}, {8, 0, 35.2, 60.0}};
}

void Print(const AssociationResult& result) {
  for (const auto& m : result.tracklets)
    std::printf("  track %d -> %s  confidence %.4f  cost %.1f  lag %.3f s  speed RMS %.4f  turn RMS %.4f  (%s)\n",
                m.track_id, m.robot_id ? std::to_string(*m.robot_id).c_str() : "none", m.confidence, m.cost, m.lag_s,
                m.rms_speed_m_s, m.rms_turn_rad_s, m.note.c_str());
}

void ExpectGroupAssociation(bool two_led) {
  const auto robots = Group();
  const World world = Simulate(robots, GroupCuts(), two_led, 7);
  const AssociationResult result = AssociateTracks(world.tracklets, world.streams);
  Print(result);
  const std::map<int, std::optional<int>> expected = {{1, 11}, {2, 12}, {3, std::nullopt}, {4, std::nullopt},
                                                      {5, 13}, {6, 11}, {7, 12},           {8, 11}};
  ASSERT_EQ(result.tracklets.size(), expected.size());
  for (const auto& m : result.tracklets) {
    EXPECT_EQ(m.robot_id, expected.at(m.track_id)) << "track " << m.track_id << ": " << m.note;
    if (m.track_id == 3) {
      EXPECT_NE(m.note.find("too still"), std::string::npos) << m.note;
    } else {
      // Motion that differs this much is told apart beyond doubt: the runner-up is tens of nats
      // behind (printed above).
      EXPECT_GT(m.confidence, 0.99) << "track " << m.track_id;
    }
    if (m.track_id == 4) {
      EXPECT_NE(m.note.find("matches no telemetry stream"), std::string::npos) << m.note;
    }
  }
  ASSERT_EQ(result.robots.size(), 4u);
  EXPECT_EQ(result.robots[0].robot_id, 11);
  EXPECT_EQ(result.robots[0].track_ids, (std::vector<int>{1, 6, 8}));
  EXPECT_EQ(result.robots[1].track_ids, (std::vector<int>{2, 7}));
  EXPECT_EQ(result.robots[2].track_ids, (std::vector<int>{5}));
  EXPECT_TRUE(result.robots[3].track_ids.empty());  // the standing robot: too still to tell
  EXPECT_EQ(result.robots[3].confidence, 0.0);
  // The joined track of robot 11 holds its three tracklets' samples, in time order, with the
  // occlusion and the crossing as gaps.
  const Trajectory& joined = result.robots[0].track;
  EXPECT_EQ(joined.size(),
            world.tracklets[0].track.size() + world.tracklets[5].track.size() + world.tracklets[7].track.size());
  EXPECT_EQ(joined.has_heading(), two_led);
  EXPECT_FALSE(joined.PositionAt(20.7, 0.25).has_value());
  EXPECT_TRUE(joined.PositionAt(30.0, 0.25).has_value());
  // The lag found is the latency left after each stream's clock fit (the minimum radio delay:
  // latency + the smallest jitter), to the grid step.
  for (const auto& m : result.tracklets) {
    if (m.track_id == 2 || m.track_id == 7) {
      EXPECT_NEAR(m.lag_s, 0.06, 0.021) << m.track_id;
    }
    if (m.track_id == 5) {
      EXPECT_NEAR(m.lag_s, 0.015, 0.021);
    }
  }
}

TEST(RobotAssociation, ThreeRobotsWithAnOcclusionACrossingALateEntryAStandingRobotAndAnUnknownMarker) {
  ExpectGroupAssociation(false);
}

TEST(RobotAssociation, TheSameGroupWithTwoLedHeadings) { ExpectGroupAssociation(true); }

TEST(RobotAssociation, TwoRobotsWithTheSameMotionGiveALowConfidenceNotAConfidentWrongAnswer) {
  auto robots = Group();
  robots[1].speed_m_s = robots[0].speed_m_s;  // robot 12 drives exactly as robot 11, elsewhere
  robots[1].turn_rad_s = robots[0].turn_rad_s;
  robots[1].led_forward_m = robots[0].led_forward_m;
  robots[1].latency_s = robots[0].latency_s;
  const World world = Simulate({robots[0], robots[1]}, {{1, 0, 0.0, 30.0}, {2, 1, 0.0, 30.0}}, false, 8);
  const AssociationResult result = AssociateTracks(world.tracklets, world.streams);
  Print(result);
  ASSERT_EQ(result.tracklets.size(), 2u);
  for (const auto& m : result.tracklets) {
    ASSERT_TRUE(m.robot_id.has_value());  // either robot explains it; which one is a coin toss...
    // ...and the confidence says so: with the same motion the exchange costs only noise.
    EXPECT_LT(m.confidence, 0.8) << m.track_id;
    EXPECT_GT(m.confidence, 0.2) << m.track_id;
  }
  EXPECT_NE(result.tracklets[0].robot_id, result.tracklets[1].robot_id);  // overlapping: different robots
}

TEST(RobotAssociation, ATrackletTooShortToTellHasNoRobot) {
  const auto robots = Group();
  const World world = Simulate({robots[0]}, {{1, 0, 10.0, 11.5}}, false, 9);
  const AssociationResult result = AssociateTracks(world.tracklets, world.streams);
  ASSERT_EQ(result.tracklets.size(), 1u);
  EXPECT_FALSE(result.tracklets[0].robot_id.has_value());
  EXPECT_NE(result.tracklets[0].note.find("too short"), std::string::npos) << result.tracklets[0].note;
}

TEST(RobotAssociation, SplitByRobotKeepsTheOrderOfEachRobotsSamples) {
  std::vector<TelemetryRecord> records;
  for (int k = 0; k < 9; ++k) {
    TimedSample s;
    s.host_time_s = k;
    s.sample.robot_id = k % 3 == 0 ? 7 : 2;
    s.sample.seq = static_cast<std::uint32_t>(k);
    records.push_back(s);
  }
  const auto streams = SplitByRobot(records);
  ASSERT_EQ(streams.size(), 2u);
  EXPECT_EQ(streams[0].robot_id, 7);  // first seen first
  EXPECT_EQ(streams[1].robot_id, 2);
  ASSERT_EQ(streams[0].records.size(), 3u);
  ASSERT_EQ(streams[1].records.size(), 6u);
  for (std::size_t i = 1; i < streams[1].records.size(); ++i)
    EXPECT_LT(streams[1].records[i - 1].sample.seq, streams[1].records[i].sample.seq);
}

TEST(RobotAssociation, ABadConfigNamesItsField) {
  AssociationConfig config;
  config.grid_period_s = 0.0;
  try {
    config.Validate();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("association.grid_period_s"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navcal::core
