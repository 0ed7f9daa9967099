#include "sim/robot/firmware.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace navcal::sim {
namespace {

TEST(SpeedPid, AntiWindupStopsTheIntegratorWhileSaturated) {
  PidConfig config;
  SpeedPid pid(config, 6.0);
  // A stalled wheel asked for full speed: the output saturates, the integrator must not run away.
  for (int i = 0; i < 1000; ++i) EXPECT_LE(pid.Update(30.0, 0.0, 0.01), 6.0);
  const double wound = pid.integral();
  EXPECT_LT(std::abs(wound), 1.0);  // without anti-windup: 30 rad/s * 10 s = 300 rad
  // Once the wheel is free and at speed, the output leaves saturation within a few periods.
  double out = 6.0;
  for (int i = 0; i < 5; ++i) out = pid.Update(5.0, 5.5, 0.01);
  EXPECT_LT(out, 6.0);
}

TEST(Firmware, OdometryUsesTheNominalParameters) {
  RobotConfig config;
  Firmware fw(config);
  fw.UpdateOdometry(0, 0);
  const int cpr = config.encoder.counts_per_rev;
  fw.UpdateOdometry(cpr, cpr);  // one wheel revolution each: straight 2 pi r
  EXPECT_NEAR(fw.odometry().x_m, 2.0 * std::numbers::pi * config.wheels.radius_m, 1e-12);
  EXPECT_NEAR(fw.odometry().theta_rad, 0.0, 1e-12);
  // Right wheel one revolution more: dtheta = 2 pi r / b.
  fw.UpdateOdometry(cpr, 2 * cpr);
  EXPECT_NEAR(fw.odometry().theta_rad, 2.0 * std::numbers::pi * config.wheels.radius_m / config.wheels.track_m, 1e-12);
}

TEST(Firmware, TelemetryCarriesCountsPoseAndMeanImu) {
  RobotConfig config;
  config.telemetry.robot_id = 7;
  Firmware fw(config);
  fw.UpdateOdometry(0, 0);
  fw.OnImu({0.1, 1.0, 0.0});
  fw.OnImu({0.3, 3.0, 0.0});
  const core::TelemetrySample s = fw.MakeTelemetry(12.345678, 200, 200);
  EXPECT_EQ(s.robot_id, 7);
  EXPECT_EQ(s.seq, 0u);
  EXPECT_EQ(s.robot_time_us, 12345678);
  EXPECT_EQ(s.enc_left, 200);
  EXPECT_EQ(s.x_um, std::llround(2.0 * std::numbers::pi * config.wheels.radius_m * 1e6));
  EXPECT_EQ(s.gyro_z_urad_s, 200000);
  EXPECT_EQ(s.accel_x_mm_s2, 2000);
  EXPECT_EQ(fw.MakeTelemetry(12.365678, 200, 200).seq, 1u);
}

TEST(RobotClock, OffsetAndDriftRoundTrip) {
  ClockConfig c;
  c.offset_s = 3.0;
  c.drift_ppm = 100.0;
  RobotClock clock(c);
  EXPECT_NEAR(clock.RobotTime(10.0), 13.0 * 1.0001, 1e-12);
  EXPECT_NEAR(clock.HostTime(clock.RobotTime(10.0)), 10.0, 1e-12);
}

}  // namespace
}  // namespace navcal::sim
