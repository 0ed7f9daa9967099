#include "core/evaluation/odometry_calibration.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

namespace navcal::core {
namespace {

/// Exact differential-drive step (arc) for wheel angle increments.
void ArcStep(Pose2& p, double& theta, double phi_l, double phi_r, double rl, double rr, double b) {
  const double d = (rr * phi_r + rl * phi_l) / 2.0, dth = (rr * phi_r - rl * phi_l) / b;
  const double chord = std::abs(dth) > 1e-12 ? 2.0 * d / dth * std::sin(dth / 2.0) : d;
  p.x_m += chord * std::cos(theta + dth / 2.0);
  p.y_m += chord * std::sin(theta + dth / 2.0);
  theta += dth;
  p.theta_rad = WrapAngle(theta);
}

struct Drive {
  std::vector<EncoderSample> enc;
  std::vector<Eigen::Vector2d> pos;
  std::vector<double> heading;
};

/// A 180 s drive of the true robot (speed and turn rate varying, both directions), simulated at
/// 1 kHz, sampled at 50 Hz: quantised encoder counts (200 per revolution) and a camera-like
/// reference with 1 mm and 5 mrad noise. `turn_scale` 0 gives a straight line.
Drive Simulate(const OdometryParameters& truth, double turn_scale, std::uint64_t seed) {
  Drive d;
  std::mt19937_64 rng(seed);
  const auto noise = [&](double sigma) {
    double z = -6.0;
    for (int j = 0; j < 12; ++j) z += static_cast<double>(rng() >> 11) / 9007199254740992.0;
    return sigma * z;
  };
  Pose2 p;
  double theta = 0.0, wl = 0.0, wr = 0.0;  // true wheel angles, radians
  const double dt = 0.001;
  for (int i = 0; i <= 180000; ++i) {
    const double t = i * dt;
    if (i % 20 == 0) {
      const auto counts = [&](double w) {
        return static_cast<std::int64_t>(std::floor(w / (2 * std::numbers::pi) * truth.counts_per_rev));
      };
      d.enc.push_back({t, counts(wl), counts(wr)});
      d.pos.emplace_back(p.x_m + noise(1e-3), p.y_m + noise(1e-3));
      d.heading.push_back(WrapAngle(theta + noise(5e-3)));
    }
    const double v = 0.2 + 0.1 * std::sin(0.3 * t);
    const double w = turn_scale * (1.0 * std::sin(0.5 * t) + 0.6 * std::sin(1.3 * t + 0.5));
    const double dl = (v - w * truth.track_m / 2.0) / truth.left_radius_m * dt;
    const double dr = (v + w * truth.track_m / 2.0) / truth.right_radius_m * dt;
    ArcStep(p, theta, dl, dr, truth.left_radius_m, truth.right_radius_m, truth.track_m);
    wl += dl;
    wr += dr;
  }
  return d;
}

TEST(OdometryCalibration, RecoversRadiiAndTrackWithCovariance) {
  const OdometryParameters nominal;  // 35 mm, 35 mm, 170 mm, 200 counts
  OdometryParameters truth = nominal;
  truth.left_radius_m = 0.0345;
  truth.right_radius_m = 0.0352;
  truth.track_m = 0.1725;
  const auto d = Simulate(truth, 1.0, 3);
  OdometryCalibrationConfig cfg;
  cfg.interval_s = 2.0;  // a count is 6.5 mrad of heading: longer intervals average it out
  const auto out = CalibrateOdometry(d.enc, d.pos, d.heading, nominal, cfg);
  ASSERT_TRUE(out.calibration) << out.message;
  const auto& c = *out.calibration;
  // Tolerance 0.2% (70 um on a radius): 90 intervals with count quantisation and 5 mrad heading
  // noise leave about 0.05% standard error; the bound also covers the uncorrelated-J/b shortcut.
  EXPECT_NEAR(c.parameters.left_radius_m, truth.left_radius_m, 0.002 * truth.left_radius_m);
  EXPECT_NEAR(c.parameters.right_radius_m, truth.right_radius_m, 0.002 * truth.right_radius_m);
  EXPECT_NEAR(c.parameters.track_m, truth.track_m, 0.002 * truth.track_m);
  EXPECT_NEAR(c.e_d, 0.0352 / 0.0345, 0.003);
  EXPECT_NEAR(c.e_b, 0.1725 / 0.17, 0.003);
  // The covariance is honest: the true values lie within 4 sigma, and sigma is not absurdly large.
  EXPECT_LT(std::abs(c.parameters.left_radius_m - truth.left_radius_m), 4 * c.left_radius_std_m + 1e-6);
  EXPECT_LT(std::abs(c.parameters.track_m - truth.track_m), 4 * c.track_std_m + 1e-6);
  EXPECT_LT(c.left_radius_std_m, 0.001 * truth.left_radius_m);
  EXPECT_GT(c.total_rotation_rad, 2 * std::numbers::pi);

  // Re-integration: with the fitted parameters the dead-reckoned path stays far closer to the
  // truth than with the nominal ones.
  const Pose2 start{d.pos[0].x(), d.pos[0].y(), 0.0};
  const auto before = IntegrateEncoders(d.enc, nominal, start);
  const auto after = IntegrateEncoders(d.enc, c.parameters, start);
  double max_before = 0.0, max_after = 0.0;
  for (std::size_t i = 0; i < d.enc.size(); ++i) {
    max_before = std::max(max_before, std::hypot(before[i].x_m - d.pos[i].x(), before[i].y_m - d.pos[i].y()));
    max_after = std::max(max_after, std::hypot(after[i].x_m - d.pos[i].x(), after[i].y_m - d.pos[i].y()));
  }
  EXPECT_LT(max_after, 0.25 * max_before) << max_before << " -> " << max_after;
}

TEST(OdometryCalibration, RefusesTooLittleRotation) {
  const OdometryParameters nominal;
  const auto d = Simulate(nominal, 0.0, 4);  // straight ahead for 36 m
  const auto out = CalibrateOdometry(d.enc, d.pos, d.heading, nominal);
  EXPECT_FALSE(out.calibration);
  EXPECT_NE(out.message.find("too little rotation"), std::string::npos) << out.message;
  // Too few samples: a reason, no exception.
  const auto few = CalibrateOdometry({d.enc[0]}, {d.pos[0]}, {0.0}, nominal);
  EXPECT_FALSE(few.calibration);
  EXPECT_FALSE(few.message.empty());
}

TEST(OdometryCalibration, IntegrationFollowsACircle) {
  // Right wheel 2 counts, left 1 count per step: a circle of radius b (r_R + r_L) / (2 (r_R - r_L)) for equal radii...
  OdometryParameters p;
  std::vector<EncoderSample> enc;
  for (int i = 0; i <= 2000; ++i) enc.push_back({i * 0.01, i * 1, i * 2});
  const auto poses = IntegrateEncoders(enc, p);
  const double phi = 2 * std::numbers::pi / p.counts_per_rev;
  const double d = p.left_radius_m * phi * 1.5, dth = p.left_radius_m * phi / p.track_m;
  const double radius = d / dth;  // 0.255 m
  for (std::size_t i = 0; i < poses.size(); i += 250) {
    const double th = static_cast<double>(i) * dth;
    // Mid-step integration of an arc: chord error O(dth^3) per step, here < 1 um in total.
    EXPECT_NEAR(poses[i].x_m, radius * std::sin(th), 1e-6) << i;
    EXPECT_NEAR(poses[i].y_m, radius * (1 - std::cos(th)), 1e-6) << i;
    EXPECT_NEAR(WrapAngle(poses[i].theta_rad - th), 0.0, 1e-9);
  }
}

/// Drives a UMBmark square by the nominal odometry (straight legs, turns on the spot) with the
/// true robot and returns true final position minus the believed one (the start).
UmbmarkRun Square(const OdometryParameters& nominal, const OdometryParameters& truth, double side, bool cw) {
  Pose2 p;
  double theta = 0.0;
  const int steps = 2000;
  for (int leg = 0; leg < 4; ++leg) {
    const double phi = side / nominal.left_radius_m;
    for (int i = 0; i < steps; ++i)
      ArcStep(p, theta, phi / steps, phi / steps, truth.left_radius_m, truth.right_radius_m, truth.track_m);
    const double turn = (cw ? -1.0 : 1.0) * std::numbers::pi / 2.0 * (nominal.track_m / 2.0) / nominal.left_radius_m;
    for (int i = 0; i < steps; ++i)
      ArcStep(p, theta, -turn / steps, turn / steps, truth.left_radius_m, truth.right_radius_m, truth.track_m);
  }
  return {p.x_m, p.y_m};
}

TEST(OdometryCalibration, UmbmarkRecoversEdAndEb) {
  const OdometryParameters nominal;
  OdometryParameters truth = nominal;
  truth.left_radius_m = 0.035 * (1 - 0.0005);
  truth.right_radius_m = 0.035 * (1 + 0.0005);  // E_d = 1.001, typical of Borenstein's robots
  truth.track_m = 0.17 * 1.01;                  // E_b = 1.01
  const double side = 4.0;
  const auto r =
      Umbmark({Square(nominal, truth, side, true)}, {Square(nominal, truth, side, false)}, side, nominal.track_m);
  ASSERT_TRUE(r);
  // UMBmark is first order in the error angles (here alpha 16 mrad, beta 24 mrad per leg): a
  // tenth of each correction remains. (With E_d = 1.004 the 94 mrad per leg already costs 10%.)
  EXPECT_NEAR(r->e_d, 1.0005 / 0.9995, 1e-4) << r->e_d;
  EXPECT_NEAR(r->e_b, 1.01, 1e-3) << r->e_b;
  EXPECT_GT(r->e_max_syst_m, 0.01);
  EXPECT_FALSE(Umbmark({}, {{0, 0}}, side, 0.17));
}

}  // namespace
}  // namespace navcal::core
