#include "core/evaluation/trajectory.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace navcal::core {
namespace {

TEST(Trajectory, InterpolatesPositionLinearlyAndHeadingAcrossTheWrap) {
  const Trajectory t({{0.0, 0.0, 0.0, 3.0}, {1.0, 1.0, 2.0, -3.0}}, true);
  const auto p = t.PositionAt(0.25);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 0.25, 1e-15);
  EXPECT_NEAR(p->y(), 0.5, 1e-15);
  // 3 rad to -3 rad is 0.283 rad through pi, not 6 rad through 0.
  const double half = WrapAngle(3.0 + 0.5 * (2.0 * std::numbers::pi - 6.0));
  EXPECT_NEAR(*t.HeadingAt(0.5), half, 1e-12);
  EXPECT_GT(std::abs(*t.HeadingAt(0.5)), 3.0);
}

TEST(Trajectory, RefusesOutsideTheSpanAndInsideLongGaps) {
  const Trajectory t({{0.0, 0, 0, 0}, {0.04, 1, 0, 0}, {1.0, 2, 0, 0}}, false);
  EXPECT_FALSE(t.PositionAt(-0.001));
  EXPECT_FALSE(t.PositionAt(1.001));
  EXPECT_TRUE(t.PositionAt(0.02, 0.1));
  EXPECT_FALSE(t.PositionAt(0.5, 0.1));  // 0.96 s gap: a lost marker, not a position
  EXPECT_TRUE(t.PositionAt(1.0, 0.1));   // on a sample: exact, whatever the gap
  EXPECT_FALSE(t.HeadingAt(0.02));       // no heading
}

TEST(Trajectory, RejectsUnorderedTimes) {
  EXPECT_THROW(Trajectory({{1.0, 0, 0, 0}, {1.0, 1, 0, 0}}, false), std::invalid_argument);
}

TEST(Trajectory, SmoothingKeepsUniformMotionAndReducesNoise) {
  std::vector<TimedPose> line, noisy;
  for (int i = 0; i < 250; ++i) {
    const double t = i * 0.04;
    line.push_back({t, 0.3 * t, -0.1 * t, 0.0});
    // Deterministic +-1 mm alternating "noise".
    noisy.push_back({t, 0.3 * t + ((i % 2) ? 1e-3 : -1e-3), -0.1 * t, 0.0});
  }
  const auto smooth_line = Trajectory(line, false).Smoothed(0.2);
  for (std::size_t i = 0; i < line.size(); ++i) {
    // Uniform motion: the centred mean is the centre (rounding only), also at the ends.
    EXPECT_NEAR(smooth_line.poses()[i].x_m, line[i].x_m, 1e-12) << i;
  }
  const auto smooth_noisy = Trajectory(noisy, false).Smoothed(0.2);
  // A 5-sample window of alternating +-1 mm leaves 0.2 mm.
  EXPECT_NEAR(smooth_noisy.poses()[100].x_m, line[100].x_m, 0.21e-3);
}

TEST(Trajectory, MotionHeadingFollowsACircle) {
  std::vector<TimedPose> circle;
  for (int i = 0; i <= 500; ++i) {
    const double a = i * 0.01;
    circle.push_back({i * 0.04, std::cos(a), std::sin(a), 0.0});
  }
  const auto h = Trajectory(circle, false).WithMotionHeading(0.1);
  ASSERT_TRUE(h.has_heading());
  for (std::size_t i = 10; i + 10 < circle.size(); i += 50) {
    const double a = static_cast<double>(i) * 0.01;
    // Tangent direction; central differences over +-0.1 s on a circle are exact up to rounding.
    EXPECT_NEAR(WrapAngle(h.poses()[i].theta_rad - (a + std::numbers::pi / 2)), 0.0, 1e-9) << i;
  }
}

TEST(Trajectory, PoseTrackRoundTripKeepsHeadingOrItsAbsence) {
  const Trajectory t({{10.0, 1.25, -0.5, 2.5}, {10.04, 1.26, -0.49, -3.1}, {10.08, 1.27, -0.48, 0.1}}, true);
  const Trajectory back = PlanarTrajectory(ToPoseTrack(t));
  ASSERT_TRUE(back.has_heading());
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(back.poses()[i].x_m, t.poses()[i].x_m);
    EXPECT_NEAR(WrapAngle(back.poses()[i].theta_rad - t.poses()[i].theta_rad), 0.0, 1e-15);
  }
  const Trajectory none({{0.0, 0, 0, 0}, {1.0, 1, 0, 0}}, false);
  EXPECT_FALSE(PlanarTrajectory(ToPoseTrack(none)).has_heading());
}

}  // namespace
}  // namespace navcal::core
