#include "core/evaluation/evaluation.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "tests/core/irwin_hall.hpp"

namespace navcal::core {
namespace {

/// A synthetic recording with known truth: the robot stands still for 15 s, then drives 135 s
/// with varying speed and turn rate (both directions). Its wheels differ from what the firmware
/// assumes, so the odometry drifts systematically.
struct Recording {
  Trajectory camera;                       ///< 25 Hz, host clock, 1 mm / 5 mrad noise
  std::vector<TelemetryRecord> telemetry;  ///< 50 Hz
  std::vector<double> truth_t;             ///< host times the telemetry content refers to
  std::vector<Pose2> truth_pose;           ///< exact poses at those times (floor frame)
  std::vector<Pose2> odom_pose;            ///< exact firmware odometry at those times
  OdometryParameters truth_params;
};

constexpr double kLatency = 0.030;     // firmware stamps 30 ms after the sensors were read
constexpr double kRadioFloor = 0.005;  // minimum radio delay, seconds
constexpr double kSkew = -60e-6;
constexpr double kGyroBias = 0.01;  // rad/s

Recording MakeRecording() {
  Recording r;
  const OdometryParameters nominal;
  r.truth_params = nominal;
  // Wheel errors of a tenth of a millimetre: a few mm/m of drift, like the paper's robot.
  r.truth_params.left_radius_m = 0.03496;
  r.truth_params.right_radius_m = 0.03504;
  r.truth_params.track_m = 0.1703;
  const auto& tp = r.truth_params;
  std::mt19937_64 rng(42);
  const Pose2 floor_start{1.1, 0.8, 0.7};
  double x = 0, y = 0, th = 0, wl = 0, wr = 0;  // truth in the start frame, wheel angles
  // Firmware odometry from quantised counts.
  double ox = 0, oy = 0, oth = 0;
  std::int64_t last_l = 0, last_r = 0;
  const double dt = 0.001, host0 = 5000.0, robot0 = 12.0;
  std::vector<TimedPose> cam;
  // Telemetry content of sample k is the state at host time t_k; its robot stamp is t_k + latency.
  for (int i = 0; i <= 150000; ++i) {
    const double t = i * dt;
    const double host = host0 + t;
    const Pose2 truth = floor_start * Pose2{x, y, th};
    if (i % 40 == 0)
      cam.push_back({host, truth.x_m + 1e-3 * Gauss(rng), truth.y_m + 1e-3 * Gauss(rng),
                     WrapAngle(truth.theta_rad + 5e-3 * Gauss(rng))});
    const double moving = t < 15.0 ? 0.0 : 1.0;
    const double v = moving * (0.25 + 0.1 * std::sin(0.2 * t));
    const double w = moving * (0.9 * std::sin(0.45 * t) + 0.5 * std::sin(1.1 * t + 1.0));
    if (i % 20 == 0) {
      const auto counts = [&](double a) {
        return static_cast<std::int64_t>(std::floor(a / (2 * std::numbers::pi) * 200.0));
      };
      const std::int64_t cl = counts(wl), cr = counts(wr);
      const double pl = 2 * std::numbers::pi * static_cast<double>(cl - last_l) / 200.0,
                   pr = 2 * std::numbers::pi * static_cast<double>(cr - last_r) / 200.0;
      const double d = (nominal.right_radius_m * pr + nominal.left_radius_m * pl) / 2,
                   dth = (nominal.right_radius_m * pr - nominal.left_radius_m * pl) / nominal.track_m;
      ox += d * std::cos(oth + dth / 2), oy += d * std::sin(oth + dth / 2), oth += dth;
      last_l = cl, last_r = cr;
      TelemetrySample s;
      s.seq = static_cast<std::uint32_t>(r.telemetry.size());
      s.robot_time_us = std::llround(((t + kLatency) / (1.0 + kSkew) + robot0) * 1e6);
      s.enc_left = cl, s.enc_right = cr;
      s.x_um = std::llround(ox * 1e6), s.y_um = std::llround(oy * 1e6),
      s.theta_urad = std::llround(WrapAngle(oth) * 1e6);
      s.gyro_z_urad_s = std::llround((w + kGyroBias + 0.002 * Gauss(rng)) * 1e6);
      const double receive = host + kLatency + kRadioFloor -
                             0.004 * std::log((static_cast<double>(rng() >> 11) + 0.5) / 9007199254740992.0);
      r.telemetry.push_back({receive, s});
      r.truth_t.push_back(host);
      r.truth_pose.push_back(truth);
      r.odom_pose.push_back({ox, oy, WrapAngle(oth)});
    }
    const double dl = (v - w * tp.track_m / 2) / tp.left_radius_m * dt,
                 dr = (v + w * tp.track_m / 2) / tp.right_radius_m * dt;
    const double d = (tp.right_radius_m * dr + tp.left_radius_m * dl) / 2,
                 dth = (tp.right_radius_m * dr - tp.left_radius_m * dl) / tp.track_m;
    x += d * std::cos(th + dth / 2), y += d * std::sin(th + dth / 2), th += dth;
    wl += dl, wr += dr;
  }
  r.camera = Trajectory(std::move(cam), true);
  return r;
}

TEST(Evaluation, SyntheticRecordingRecoversSyncDriftCalibrationAndGyro) {
  const auto rec = MakeRecording();
  const auto result = EvaluateRecording(rec.camera, rec.telemetry);

  // Clock: robot stamp -> host time of the content + latency + radio floor, to 1 ms.
  ASSERT_TRUE(result.sync.clock) << result.sync.clock_note;
  EXPECT_NEAR(result.sync.clock->skew, kSkew, 3e-6);  // 150 s, 0.1 ms floor scatter: ~1 ppm
  const auto& first = rec.telemetry.front().sample;
  EXPECT_NEAR(result.sync.clock->HostTime(static_cast<double>(first.robot_time_us) * 1e-6),
              rec.truth_t.front() + kLatency + kRadioFloor, 1e-3);
  // Latency by gyro vs camera heading rate: the content is kLatency + kRadioFloor late, to 1 ms.
  ASSERT_TRUE(result.sync.latency) << result.sync.latency_note;
  EXPECT_EQ(result.sync.latency_signal, "gyro_rate");
  EXPECT_NEAR(result.sync.time_offset_s, -(kLatency + kRadioFloor), 1e-3);

  // Drift: the camera-measured rate within 10% of the exact one (the target; aim 3%).
  DriftConfig exact_cfg;
  exact_cfg.bootstrap_replicates = 10;
  std::vector<Pose2> odom_in_floor;
  {
    // Exact: the firmware odometry aligned with the exact initial fit, against the exact poses.
    std::vector<Eigen::Vector2d> ref;
    for (const auto& p : rec.truth_pose) ref.emplace_back(p.x_m, p.y_m);
    std::vector<double> heading;
    for (const auto& p : rec.truth_pose) heading.push_back(p.theta_rad);
    const auto a = AlignOdometry(rec.truth_t, rec.odom_pose, ref, heading, {});
    ASSERT_TRUE(a);
    for (const auto& p : rec.odom_pose) odom_in_floor.push_back(a->floor_from_odom * p);
  }
  const auto exact = EvaluateDrift(rec.truth_t, rec.truth_pose, odom_in_floor, true, exact_cfg);
  ASSERT_TRUE(exact.rate && result.drift.rate) << result.drift.rate_note;
  EXPECT_NEAR(*result.drift.rate, *exact.rate, 0.10 * *exact.rate) << *result.drift.rate << " vs " << *exact.rate;
  EXPECT_NEAR(result.drift.max_error_m, exact.max_error_m, 0.10 * exact.max_error_m + 0.002);
  ASSERT_TRUE(result.drift.rate_ci_lo && result.drift.rate_ci_hi);
  EXPECT_LT(*result.drift.rate_ci_lo, *result.drift.rate);
  EXPECT_GT(*result.drift.rate_ci_hi, *result.drift.rate);
  EXPECT_EQ(result.heading_source, "reference");
  ASSERT_TRUE(result.alignment);
  EXPECT_EQ(result.alignment->method, AlignmentMethod::kInitialSegment);

  // Odometry calibration: the true wheels to 0.1% (measured: 0.03-0.06%), and the re-integrated
  // drift shrinks.
  const auto& cal = result.odometry.calibration;
  ASSERT_TRUE(cal.calibration) << cal.message;
  EXPECT_NEAR(cal.calibration->parameters.left_radius_m, rec.truth_params.left_radius_m, 0.001 * 0.035);
  EXPECT_NEAR(cal.calibration->parameters.right_radius_m, rec.truth_params.right_radius_m, 0.001 * 0.035);
  EXPECT_NEAR(cal.calibration->parameters.track_m, rec.truth_params.track_m, 0.001 * 0.17);
  ASSERT_TRUE(result.odometry.before && result.odometry.after);
  ASSERT_TRUE(result.odometry.before->rate && result.odometry.after->rate);
  EXPECT_NEAR(*result.odometry.before->rate, *result.drift.rate, 0.05 * *result.drift.rate);  // same firmware maths
  EXPECT_LT(*result.odometry.after->rate, 0.5 * *result.odometry.before->rate);

  // Gyro: bias from the 15 s static start; heading drift = bias.
  ASSERT_TRUE(result.gyro.bias_rad_s) << result.gyro.note;
  EXPECT_EQ(result.gyro.bias_source, "static_segment");
  EXPECT_NEAR(*result.gyro.bias_rad_s, kGyroBias, 1e-3);  // 2 mrad/s noise over 750 samples: 0.1 mrad/s
  ASSERT_TRUE(result.gyro.heading_drift_rad_per_s);
  EXPECT_NEAR(*result.gyro.heading_drift_rad_per_s, kGyroBias, 1e-3);
  EXPECT_FALSE(result.gyro.allan.empty());

  std::printf(
      "measured: skew %.2f ppm (true %.2f), offset %.2f ms (true %.2f), drift %.4f mm/m (exact %.4f) "
      "CI [%.4f, %.4f], max %.2f mm (exact %.2f), r_L %.4f r_R %.4f b %.4f mm, drift after %.4f mm/m, "
      "gyro bias %.5f rad/s\n",
      result.sync.clock->skew * 1e6, kSkew * 1e6, -result.sync.time_offset_s * 1e3, (kLatency + kRadioFloor) * 1e3,
      *result.drift.rate * 1e3, *exact.rate * 1e3, *result.drift.rate_ci_lo * 1e3, *result.drift.rate_ci_hi * 1e3,
      result.drift.max_error_m * 1e3, exact.max_error_m * 1e3, cal.calibration->parameters.left_radius_m * 1e3,
      cal.calibration->parameters.right_radius_m * 1e3, cal.calibration->parameters.track_m * 1e3,
      *result.odometry.after->rate * 1e3, *result.gyro.bias_rad_s);

  // Determinism: the same input gives the same figures.
  const auto again = EvaluateRecording(rec.camera, rec.telemetry);
  EXPECT_EQ(*again.drift.rate, *result.drift.rate);
  EXPECT_EQ(*again.drift.rate_ci_lo, *result.drift.rate_ci_lo);
}

TEST(Evaluation, SingleMarkerRecordingUsesMotionHeading) {
  // The same run seen with one LED: no camera heading. Latency from speed, heading from motion.
  const auto rec = MakeRecording();
  std::vector<TimedPose> positions = rec.camera.poses();
  for (auto& p : positions) p.theta_rad = 0.0;
  const auto result = EvaluateRecording(Trajectory(positions, false), rec.telemetry);
  EXPECT_EQ(result.heading_source, "motion");
  ASSERT_TRUE(result.sync.latency) << result.sync.latency_note;
  EXPECT_EQ(result.sync.latency_signal, "gyro_rate");  // against the heading rate of the motion
  // The heading from motion is held while the robot spins on the spot and catches up after, so
  // its rate against the gyro's peaks 1.7 ms early (33.3 ms, the same to 0.1 ms whether the
  // vertex is fitted over +-1 ms or +-5 ms of fine lags); the grid parabola used before happened
  // to land within 1 ms. 2.5 ms: that bias and the motion heading's noise.
  EXPECT_NEAR(result.sync.time_offset_s, -(kLatency + kRadioFloor), 2.5e-3);
  ASSERT_TRUE(result.drift.rate);
  EXPECT_FALSE(result.drift.heading_rate_rad_per_m);  // no measured heading: null, not a guess
  EXPECT_FALSE(result.gyro.heading_drift_rad_per_s);
  // Odometry calibration from positions alone: the true wheels to 0.1%, as with a heading, and
  // the marker found on the axle midpoint (to 1 mm); the drift shrinks as with a heading.
  const auto& cal = result.odometry.calibration;
  ASSERT_TRUE(cal.calibration) << cal.message;
  EXPECT_EQ(cal.calibration->method, "positions");
  EXPECT_NEAR(cal.calibration->parameters.left_radius_m, rec.truth_params.left_radius_m, 0.001 * 0.035);
  EXPECT_NEAR(cal.calibration->parameters.right_radius_m, rec.truth_params.right_radius_m, 0.001 * 0.035);
  EXPECT_NEAR(cal.calibration->parameters.track_m, rec.truth_params.track_m, 0.001 * 0.17);
  EXPECT_LT(cal.calibration->marker_offset_m.norm(), 1e-3);
  ASSERT_TRUE(result.odometry.before && result.odometry.after);
  ASSERT_TRUE(result.odometry.before->rate && result.odometry.after->rate);
  EXPECT_LT(*result.odometry.after->rate, 0.5 * *result.odometry.before->rate);
  std::printf("single marker: offset %.2f ms, drift %.4f mm/m, r_L %.4f r_R %.4f b %.4f mm, drift after %.4f mm/m\n",
              -result.sync.time_offset_s * 1e3, *result.drift.rate * 1e3,
              cal.calibration->parameters.left_radius_m * 1e3, cal.calibration->parameters.right_radius_m * 1e3,
              cal.calibration->parameters.track_m * 1e3, *result.odometry.after->rate * 1e3);
}

TEST(Evaluation, RemeasuringTheRateAgainstTheSameReferenceGivesTheRate) {
  // RemeasureDriftRate (the floor model's share of the interval, 40 times a run) redoes only the
  // alignment and the slope: against the evaluation's own reference it gives the evaluation's
  // rate. The estimate it starts from is already aligned, so the second fit is the identity up to
  // rounding (1e-12 of a metre in a 10 m path), and the slope with it.
  const auto rec = MakeRecording();
  std::vector<TimedPose> positions = rec.camera.poses();
  for (auto& p : positions) p.theta_rad = 0.0;
  const Trajectory reference(positions, false);
  const EvaluationConfig config;
  const auto result = EvaluateRecording(reference, rec.telemetry, config);
  ASSERT_TRUE(result.drift.rate);
  const auto again = RemeasureDriftRate(result, reference, config);
  ASSERT_TRUE(again);
  EXPECT_NEAR(*again, *result.drift.rate, 1e-9 * std::abs(*result.drift.rate) + 1e-12);
  // And it follows the reference: a reference pushed sideways by 2 mm per metre of its own path
  // adds that much error growth, which the initial-segment fit cannot absorb: the slope moves by
  // the order of 2 mm/m (a loop turns the push against and along the odometry's own error).
  std::vector<TimedPose> pushed = positions;
  double path_m = 0.0;
  for (std::size_t i = 1; i < pushed.size(); ++i) {
    path_m += std::hypot(positions[i].x_m - positions[i - 1].x_m, positions[i].y_m - positions[i - 1].y_m);
    pushed[i].y_m += 0.002 * path_m;
  }
  const auto moved = RemeasureDriftRate(result, Trajectory(pushed, false), config);
  ASSERT_TRUE(moved);
  EXPECT_GT(std::abs(*moved - *result.drift.rate), 5e-4);
}

TEST(Evaluation, TrajectoriesWithAnOffsetAndNoHeading) {
  // Truth at 100 Hz, estimate at 30 Hz, 80 ms late, in the same frame, with 3 mm/m sideways drift.
  std::vector<TimedPose> truth, est;
  const auto pos = [](double t) {
    return Eigen::Vector2d(0.8 * std::sin(0.15 * t), 0.5 * std::sin(0.3 * t) + 0.1 * std::sin(1.3 * t));
  };
  double s = 0.0;
  Eigen::Vector2d last = pos(0.0);
  for (int i = 0; i <= 9000; ++i) {
    const double t = i * 0.01;
    const Eigen::Vector2d p = pos(t);
    truth.push_back({t, p.x(), p.y(), 0.0});
    s += (p - last).norm();
    last = p;
    if (i % 3 == 0) {
      const Eigen::Vector2d q = pos(t);  // content at t, stamped t + 0.08
      est.push_back({t + 0.08, q.x() + 0.003 * s, q.y(), 0.0});
    }
  }
  EvaluationConfig cfg;
  cfg.alignment.method = AlignmentMethod::kNone;
  const auto r = EvaluateTrajectories(Trajectory(truth, false), Trajectory(est, false), cfg);
  ASSERT_TRUE(r.sync.latency) << r.sync.latency_note;
  EXPECT_EQ(r.sync.latency_signal, "speed");
  EXPECT_NEAR(r.sync.time_offset_s, -0.08, 1e-3);
  ASSERT_TRUE(r.drift.rate);
  EXPECT_NEAR(*r.drift.rate, 0.003, 0.0001);  // interpolation + 1 ms residual offset: < 0.1 mm/m
  EXPECT_EQ(r.heading_source, "motion");
  EXPECT_FALSE(r.drift.heading_rate_rad_per_m);
}

TEST(Evaluation, NoOverlapIsAnInputError) {
  const Trajectory a({{0, 0, 0, 0}, {1, 1, 0, 0}}, false), b({{10, 0, 0, 0}, {11, 1, 0, 0}}, false);
  EvaluationConfig cfg;
  cfg.latency_mode = LatencyMode::kFixed;
  EXPECT_THROW(EvaluateTrajectories(a, b, cfg), InputError);
}

}  // namespace
}  // namespace navcal::core
