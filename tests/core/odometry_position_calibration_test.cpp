#include "core/evaluation/odometry_position_calibration.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "core/evaluation/alignment.hpp"
#include "core/evaluation/drift.hpp"
#include "tests/core/irwin_hall.hpp"

namespace navcal::core {
namespace {

constexpr double kCameraSigma = 0.5e-3;  // metres: the paper rig's marker noise, about 1/7 px
constexpr double kSlipSigma = 0.0005;    // random creep of each wheel's effective radius (the simulator's default)

/// A single-marker run: encoder counts and camera positions at 50 Hz, exact axle poses.
struct MarkerRun {
  std::vector<EncoderSample> enc;
  std::vector<Eigen::Vector2d> camera;  ///< marker, with noise
  std::vector<Pose2> truth;             ///< axle, exact
};

/// The paper's kind of route, driven by the true robot: straight legs of 0.6-1.6 m at 0.3 m/s
/// with a turn on the spot at every corner (90 degrees and odd angles, both directions, net
/// rotation small), simulated at 1 kHz with wheel creep (Gauss-Markov, 0.5 s) and quantised
/// counts (200 per revolution). `turns` false drives back and forth along a line (reversing).
MarkerRun Drive(const OdometryParameters& truth, const Eigen::Vector2d& marker_offset, bool turns, std::uint64_t seed) {
  MarkerRun run;
  std::mt19937_64 rng(seed);
  // (kind, amount): 0 straight metres, 1 turn radians.
  std::vector<std::pair<int, double>> plan;
  for (int leg = 0; leg < 40; ++leg) {
    plan.push_back({0, (0.6 + 0.25 * (leg % 5)) * (turns || leg % 2 == 0 ? 1.0 : -1.0)});
    if (turns) plan.push_back({1, (leg % 6 < 3 ? 1.0 : -1.0) * (leg % 4 == 3 ? 2.1 : std::numbers::pi / 2.0)});
  }
  const double dt = 0.001, v = 0.3, w = 2.0;
  Pose2 p{0.4, 0.5, 0.3};
  double theta = p.theta_rad, wl = 0.0, wr = 0.0, slip_l = 0.0, slip_r = 0.0, t = 0.0;
  const double phi = std::exp(-dt / 0.5), step_sigma = kSlipSigma * std::sqrt(1.0 - phi * phi);
  long tick = 0;
  const auto sample = [&] {
    const auto counts = [&](double a) {
      return static_cast<std::int64_t>(std::floor(a / (2 * std::numbers::pi) * truth.counts_per_rev));
    };
    run.enc.push_back({t, counts(wl), counts(wr)});
    const Pose2 marker = p * Pose2{marker_offset.x(), marker_offset.y(), 0.0};
    run.camera.emplace_back(marker.x_m + kCameraSigma * Gauss(rng), marker.y_m + kCameraSigma * Gauss(rng));
    run.truth.push_back(p);
  };
  sample();
  for (const auto& [kind, amount] : plan) {
    const double duration = std::abs(amount) / (kind == 0 ? v : w) + 0.4;  // and 0.4 s standing
    const double sign = amount < 0 ? -1.0 : 1.0;
    for (double u = 0.0; u < duration; u += dt) {
      const double moving = u < duration - 0.4 ? 1.0 : 0.0;
      // Wheel surface speeds of the true robot (what the speed loop achieves).
      const double sl = moving * sign * (kind == 0 ? v : -w * truth.track_m / 2.0);
      const double sr = moving * sign * (kind == 0 ? v : w * truth.track_m / 2.0);
      slip_l = phi * slip_l + step_sigma * Gauss(rng);
      slip_r = phi * slip_r + step_sigma * Gauss(rng);
      const double dl = sl / truth.left_radius_m * dt, dr = sr / truth.right_radius_m * dt;
      const double el = truth.left_radius_m * (1 + slip_l) * dl, er = truth.right_radius_m * (1 + slip_r) * dr;
      const double d = (el + er) / 2.0, dth = (er - el) / truth.track_m;
      p.x_m += d * std::cos(theta + dth / 2.0);
      p.y_m += d * std::sin(theta + dth / 2.0);
      theta += dth;
      p.theta_rad = WrapAngle(theta);
      wl += dl, wr += dr, t += dt;
      if (++tick % 20 == 0) sample();
    }
  }
  return run;
}

OdometryParameters TrueWheels() {
  OdometryParameters truth;  // nominal 35 / 35 / 170 mm
  truth.left_radius_m = 0.03485;
  truth.right_radius_m = 0.03512;  // E_d = 1.0077
  truth.track_m = 0.1728;          // E_b = 1.0165
  return truth;
}

/// Drift rate (m/m) of dead reckoning with `params` (and the marker offset) against the camera,
/// aligned over the first seconds as the report does.
double DriftRate(const MarkerRun& run, const OdometryParameters& params, const Eigen::Vector2d& offset) {
  const auto poses = MarkerPoses(IntegrateEncoders(run.enc, params), offset);
  std::vector<double> t;
  std::vector<Pose2> ref;
  for (std::size_t i = 0; i < run.enc.size(); ++i) t.push_back(run.enc[i].t_s);
  for (const auto& c : run.camera) ref.push_back({c.x(), c.y(), 0.0});
  const auto a = AlignOdometry(t, poses, run.camera, {}, {});
  EXPECT_TRUE(a);
  std::vector<Pose2> aligned;
  for (const auto& q : poses) aligned.push_back(a->floor_from_odom * q);
  DriftConfig cfg;
  cfg.bootstrap_replicates = 2;
  return EvaluateDrift(t, ref, aligned, false, cfg).rate.value_or(1e9);
}

void ExpectRecovered(const OdometryCalibration& c, const OdometryParameters& truth) {
  // 0.03% of a radius (10 um), 0.05% of the track (86 um): with 0.5 mm camera noise and wheel
  // creep, 43 windows give standard errors of about 2 um and 30 um (over 16 seeds the errors
  // scatter as the stated sigmas say); the bounds are 3-5 sigma.
  EXPECT_NEAR(c.parameters.left_radius_m, truth.left_radius_m, 0.0003 * truth.left_radius_m);
  EXPECT_NEAR(c.parameters.right_radius_m, truth.right_radius_m, 0.0003 * truth.right_radius_m);
  EXPECT_NEAR(c.parameters.track_m, truth.track_m, 0.0005 * truth.track_m);
  // The stated uncertainty is honest: the truth within 4 sigma, and sigma not inflated to make
  // that easy (below 0.02% of a radius, 0.03% of the track).
  EXPECT_LT(std::abs(c.parameters.left_radius_m - truth.left_radius_m), 4 * c.left_radius_std_m);
  EXPECT_LT(std::abs(c.parameters.right_radius_m - truth.right_radius_m), 4 * c.right_radius_std_m);
  EXPECT_LT(std::abs(c.parameters.track_m - truth.track_m), 4 * c.track_std_m);
  EXPECT_LT(c.left_radius_std_m, 0.0002 * truth.left_radius_m);
  EXPECT_LT(c.track_std_m, 0.0003 * truth.track_m);
  EXPECT_EQ(c.method, "positions");
}

TEST(OdometryPositionCalibration, RecoversWheelsFromOneMarkerWithSpins) {
  const OdometryParameters nominal, truth = TrueWheels();
  const auto run = Drive(truth, Eigen::Vector2d::Zero(), true, 11);
  const auto out = CalibrateOdometryFromPositions(run.enc, run.camera, nominal);
  ASSERT_TRUE(out.calibration) << out.message;
  const auto& c = *out.calibration;
  ExpectRecovered(c, truth);
  // The marker sits on the axle midpoint and is found there, to 1 mm (4 sigma of the stated
  // uncertainty, about 0.2 mm).
  EXPECT_NEAR(c.marker_offset_m.x(), 0.0, 1e-3);
  EXPECT_NEAR(c.marker_offset_m.y(), 0.0, 1e-3);
  const double before = DriftRate(run, nominal, Eigen::Vector2d::Zero());
  const double after = DriftRate(run, c.parameters, c.marker_offset_m);
  const double exact = DriftRate(run, truth, Eigen::Vector2d::Zero());
  // In-sample drift after calibration is no worse than before (here 100 mm/m: E_b 1.6%), and
  // within 2 mm/m of what the exact wheels give: a 2-sigma error of 4 um in r_R - r_L still
  // bends a 45 m drive by 0.03 rad, so the exact figure (0.4 mm/m, the creep) is not reachable.
  EXPECT_LE(after, before);
  EXPECT_LT(after, 0.05 * before);
  EXPECT_NEAR(after, exact, 2e-3);
  std::printf(
      "r_L %.4f (%.4f +- %.4f) r_R %.4f (%.4f +- %.4f) b %.3f (%.3f +- %.3f) mm, offset %.2f %.2f mm, "
      "cond %.0f, windows %zu, rms %.2f mm; drift %.3f -> %.3f mm/m (exact wheels %.3f)\n",
      c.parameters.left_radius_m * 1e3, truth.left_radius_m * 1e3, c.left_radius_std_m * 1e3,
      c.parameters.right_radius_m * 1e3, truth.right_radius_m * 1e3, c.right_radius_std_m * 1e3,
      c.parameters.track_m * 1e3, truth.track_m * 1e3, c.track_std_m * 1e3, c.marker_offset_m.x() * 1e3,
      c.marker_offset_m.y() * 1e3, c.condition_number, c.intervals, c.position_rms_m * 1e3, before * 1e3, after * 1e3,
      exact * 1e3);
}

TEST(OdometryPositionCalibration, RecoversAnOffsetMarker) {
  // The LED 40 mm ahead of and 15 mm right of the axle midpoint: in a spin it moves on a circle,
  // which the fit uses instead of mistaking it for drift.
  const OdometryParameters nominal, truth = TrueWheels();
  const Eigen::Vector2d offset(0.040, -0.015);
  const auto run = Drive(truth, offset, true, 12);
  const auto out = CalibrateOdometryFromPositions(run.enc, run.camera, nominal);
  ASSERT_TRUE(out.calibration) << out.message;
  const auto& c = *out.calibration;
  ExpectRecovered(c, truth);
  // 0.1 mm: 40 turns on the spot, each drawing a quarter circle of 43 mm radius seen with 0.5 mm
  // noise, give a stated sigma of about 0.02 mm; the bound is 5 sigma.
  EXPECT_NEAR(c.marker_offset_m.x(), offset.x(), 0.1e-3);
  EXPECT_NEAR(c.marker_offset_m.y(), offset.y(), 0.1e-3);
  EXPECT_LT(std::abs(c.marker_offset_m.x() - offset.x()), 4 * c.marker_offset_std_m.x());
  EXPECT_LT(std::abs(c.marker_offset_m.y() - offset.y()), 4 * c.marker_offset_std_m.y());
  EXPECT_LE(DriftRate(run, c.parameters, c.marker_offset_m), DriftRate(run, nominal, Eigen::Vector2d::Zero()));
  std::printf("offset %.2f %.2f mm (true 40, -15) +- %.2f %.2f; b %.3f mm\n", c.marker_offset_m.x() * 1e3,
              c.marker_offset_m.y() * 1e3, c.marker_offset_std_m.x() * 1e3, c.marker_offset_std_m.y() * 1e3,
              c.parameters.track_m * 1e3);

  // Without fitting the offset the same data gives a wrong track: the reason the fit has it.
  OdometryCalibrationConfig fixed;
  fixed.fit_marker_offset = false;
  const auto blind = CalibrateOdometryFromPositions(run.enc, run.camera, nominal, fixed);
  ASSERT_TRUE(blind.calibration) << blind.message;
  EXPECT_GT(std::abs(blind.calibration->parameters.track_m - truth.track_m),
            4 * std::abs(c.parameters.track_m - truth.track_m));
}

TEST(OdometryPositionCalibration, RefusesTooLittleRotation) {
  const OdometryParameters nominal, truth = TrueWheels();
  // Back and forth along one line: no rotation at all, the track is unobservable.
  const auto line = Drive(truth, Eigen::Vector2d::Zero(), false, 13);
  const auto out = CalibrateOdometryFromPositions(line.enc, line.camera, nominal);
  EXPECT_FALSE(out.calibration);
  EXPECT_NE(out.message.find("too little rotation"), std::string::npos) << out.message;
  // Too few samples: a reason, no exception.
  const auto few = CalibrateOdometryFromPositions({line.enc[0]}, {line.camera[0]}, nominal);
  EXPECT_FALSE(few.calibration);
  EXPECT_FALSE(few.message.empty());
}

TEST(OdometryPositionCalibration, StatedSigmaMatchesTheScatterOverSeeds) {
  // 8 seeded runs (a marker 10 mm ahead): every error within 3.5 sigma of its stated uncertainty,
  // and the root-mean-square of the normalised errors between 0.5 and 1.6 (1 for an honest
  // sigma; 24 values scatter by about 0.15 around it).
  const OdometryParameters nominal, truth = TrueWheels();
  double sum_z2 = 0.0;
  int count = 0;
  for (std::uint64_t seed = 100; seed < 108; ++seed) {
    const auto run = Drive(truth, Eigen::Vector2d(0.01, 0.0), true, seed);
    const auto out = CalibrateOdometryFromPositions(run.enc, run.camera, nominal);
    ASSERT_TRUE(out.calibration) << out.message;
    const auto& c = *out.calibration;
    for (const double z : {(c.parameters.left_radius_m - truth.left_radius_m) / c.left_radius_std_m,
                           (c.parameters.right_radius_m - truth.right_radius_m) / c.right_radius_std_m,
                           (c.parameters.track_m - truth.track_m) / c.track_std_m}) {
      EXPECT_LT(std::abs(z), 3.5) << "seed " << seed;
      sum_z2 += z * z, ++count;
    }
  }
  const double rms_z = std::sqrt(sum_z2 / count);
  EXPECT_GT(rms_z, 0.5);
  EXPECT_LT(rms_z, 1.6);
}

}  // namespace
}  // namespace navcal::core
