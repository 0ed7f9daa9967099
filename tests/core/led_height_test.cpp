// core::CorrectLedHeight and core::EstimateCameraCentre against a synthetic pinhole camera
// (tests/core/synthetic_rig.hpp: tilted, radial and tangential distortion applied to the pixels)
// whose projections of 3-D points are exact.
#include "core/evaluation/led_height.hpp"

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "core/calibration/floor_calibration.hpp"
#include "tests/core/synthetic_rig.hpp"

namespace navcal::core {
namespace {

// The paper's camera, 2644 mm above the floor, tilted 0.08 rad and distorted.
test::SyntheticRig Rig() {
  test::SyntheticRig rig;
  rig.tilt_rad = 0.08;
  rig.k1 = -0.2;
  rig.k2 = 0.03;
  rig.p1 = 0.002;
  return rig;
}

Eigen::Vector3d CentreOf(const test::SyntheticRig& rig) {
  return {rig.centre_in_floor_m.x(), rig.centre_in_floor_m.y(), rig.height_m};
}

// The exact floor model at height `height_m`: the point at that height whose projection is the
// pixel, by Newton's method on the projection (numerical Jacobian) to rounding. Independent of the
// formula under test: it only inverts the camera.
Eigen::Vector2d ExactMap(const test::SyntheticRig& rig, const Eigen::Vector2d& pixel, double height_m) {
  Eigen::Vector2d q = rig.centre_in_floor_m;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d r = rig.ProjectAt(q, height_m) - pixel;
    if (r.norm() < 1e-12) break;
    Eigen::Matrix2d j;
    constexpr double kStep = 1e-6;
    for (int a = 0; a < 2; ++a) {
      Eigen::Vector2d d = Eigen::Vector2d::Zero();
      d(a) = kStep;
      j.col(a) = (rig.ProjectAt(q + d, height_m) - rig.ProjectAt(q - d, height_m)) / (2.0 * kStep);
    }
    q -= j.lu().solve(r);
  }
  return q;
}

TEST(LedHeight, CorrectedPositionsAreTheExactFloorPositionsAtEveryLedHeight) {
  const test::SyntheticRig rig = Rig();
  const Eigen::Vector3d centre = CentreOf(rig);
  constexpr double kCalibration = 0.15;
  double worst = 0.0;
  for (const double led : {0.10, 0.15, 0.20}) {
    for (double x = 0.1; x <= 2.1; x += 0.25) {
      for (double y = 0.1; y <= 1.5; y += 0.2) {
        const Eigen::Vector2d truth(x, y);
        const Eigen::Vector2d mapped = ExactMap(rig, rig.ProjectAt(truth, led), kCalibration);
        const Eigen::Vector2d corrected = CorrectLedHeight(mapped, led, kCalibration, centre);
        worst = std::max(worst, (corrected - truth).norm());
      }
    }
  }
  // Noise-free: only the Newton inversion's rounding remains.
  EXPECT_LT(worst, 1e-9);
  std::printf("  worst corrected error over the view, LEDs at 0.10/0.15/0.20 m: %.2e m\n", worst);
}

TEST(LedHeight, UncorrectedFiftyMillimetresAreTwentyMillimetresAtOneMetreFromTheNadir) {
  // Why the correction matters: the model at 0.15 m places an LED 50 mm lower or higher where the
  // ray meets 0.15 m, r (h - h_c) / (C_z - h) from the truth: at r = 1 m from the nadir of the
  // 2644 mm camera 19.65 mm (0.10 m) and 20.46 mm (0.20 m) — in any direction, tilt or not.
  const test::SyntheticRig rig = Rig();
  const Eigen::Vector3d centre = CentreOf(rig);
  for (const double angle : {0.0, 2.0, 4.0}) {
    const Eigen::Vector2d truth = centre.head<2>() + Eigen::Vector2d(std::cos(angle), std::sin(angle));
    for (const auto& [led, expected_m] : {std::pair{0.10, 0.01965}, std::pair{0.20, 0.02046}}) {
      const Eigen::Vector2d mapped = ExactMap(rig, rig.ProjectAt(truth, led), 0.15);
      const double uncorrected = (mapped - truth).norm();
      EXPECT_NEAR(uncorrected, expected_m, 1e-5) << "LED at " << led << " m, direction " << angle;
      EXPECT_LT((CorrectLedHeight(mapped, led, 0.15, centre) - truth).norm(), 1e-9);
      std::printf("  LED at %.2f m, 1 m from the nadir: uncorrected %.2f mm\n", led, uncorrected * 1e3);
    }
  }
}

// A reference table of a 7 x 5 grid over the view at height `height_m`, its floor positions
// measured with noise of `sigma_m` per axis (a rangefinder), pixels exact.
std::vector<ReferencePoint> Table(const test::SyntheticRig& rig, double height_m, double sigma_m = 0.0,
                                  unsigned seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<ReferencePoint> points;
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 5; ++j) {
      const Eigen::Vector2d floor(0.25 + 0.28 * i, 0.25 + 0.28 * j);
      const Eigen::Vector2d measured =
          sigma_m > 0.0 ? Eigen::Vector2d(floor + sigma_m * Eigen::Vector2d(noise(rng), noise(rng))) : floor;
      points.push_back({std::to_string(points.size() + 1), rig.ProjectAt(floor, height_m), measured});
    }
  return points;
}

TEST(LedHeight, TheCameraCentreFromTwoCalibrationsAtTwoHeights) {
  const test::SyntheticRig rig = Rig();
  const Eigen::Vector3d truth = CentreOf(rig);
  // The robots' LED height and the floor: a lab calibrates once with the marker on the robot and
  // once with it on the floor (or on a stand). Floor positions measured to 1 mm (1 sigma per axis).
  constexpr double kHigh = 0.15, kLow = 0.0, kSigma = 0.001;
  const FloorCalibrationResult high = CalibrateFloor(Table(rig, kHigh, kSigma, 1), {});
  const FloorCalibrationResult low = CalibrateFloor(Table(rig, kLow, kSigma, 2), {});
  std::vector<Eigen::Vector2d> pixels;  // a grid over the reference pixels' hull
  double e = 0.0;                       // the larger predicted error of either model over the grid
  for (double x = 0.0; x <= 640.0; x += 20.0)
    for (double y = 0.0; y <= 480.0; y += 20.0)
      if (InsideHull(high.hull_px, {x, y}) && InsideHull(low.hull_px, {x, y})) {
        pixels.emplace_back(x, y);
        e = std::max({e, high.chosen.model.StandardError(pixels.back()).norm(),
                      low.chosen.model.StandardError(pixels.back()).norm()});
      }
  std::string why;
  const auto estimate = EstimateCameraCentre(high.chosen.model, kHigh, low.chosen.model, kLow, pixels, &why);
  ASSERT_TRUE(estimate.has_value()) << why;
  const Eigen::Vector3d error = estimate->centre_m - truth;
  // What the fit leaves: each model's error at a pixel is its standard error (at most e over the
  // grid); a ray through two points with such errors at heights 0.15 m apart is off by up to
  // e sqrt(2) (C_z - h) / 0.15 ~ 24 e at the camera. The errors are smooth over the view (a fit's
  // error, not independent noise per ray), so the centre does not average them away: 24 e
  // across the optical axis, and along it, where the rays meet at angles of at most ~0.35 rad,
  // 24 e / 0.35. Three standard errors of either.
  const double lateral = 3.0 * 24.0 * e, along = lateral / 0.35;
  std::printf(
      "  models %s / %s, fit RMS %.3f / %.3f mm, largest standard error %.3f mm; centre error (%.2f, %.2f, %.2f) "
      "mm (bounds %.1f, %.1f), rays %zu, RMS miss %.3f mm\n",
      high.chosen.model.Name().c_str(), low.chosen.model.Name().c_str(), high.chosen.fit_rms_m * 1e3,
      low.chosen.fit_rms_m * 1e3, e * 1e3, error.x() * 1e3, error.y() * 1e3, error.z() * 1e3, lateral * 1e3,
      along * 1e3, estimate->rays, estimate->rms_miss_m * 1e3);
  EXPECT_LT(error.head<2>().norm(), lateral);
  EXPECT_LT(std::abs(error.z()), along);
  EXPECT_GT(estimate->rays, 100u);

  // With that centre and the model at 0.15 m, LEDs at 0.10 and 0.20 m come out within the model's
  // own error: a centre error dC moves a corrected point by dC_xy |h - h_c| / (C_z - h_c) and
  // dC_z r |h - h_c| / (C_z - h_c)^2, both 2 % of dC or less here. Uncorrected they are up to
  // ~20 mm off at the edge of the view.
  double worst_corrected = 0.0, worst_uncorrected = 0.0;
  for (const double led : {0.10, 0.20})
    for (double x = 0.4; x <= 1.9; x += 0.25)
      for (double y = 0.4; y <= 1.3; y += 0.15) {
        const Eigen::Vector2d p(x, y);
        const Eigen::Vector2d mapped = high.chosen.model.Map(rig.ProjectAt(p, led));
        worst_uncorrected = std::max(worst_uncorrected, (mapped - p).norm());
        worst_corrected =
            std::max(worst_corrected, (CorrectLedHeight(mapped, led, kHigh, estimate->centre_m) - p).norm());
      }
  std::printf("  LEDs at 0.10/0.20 m over the inner view: worst uncorrected %.2f mm, corrected %.3f mm\n",
              worst_uncorrected * 1e3, worst_corrected * 1e3);
  EXPECT_LT(worst_corrected, 3.0 * e + 0.02 * (lateral + along));
  EXPECT_GT(worst_uncorrected, 0.015);
}

TEST(LedHeight, ATrackIsCorrectedPointByPointAndKeepsItsHeadings) {
  const test::SyntheticRig rig = Rig();
  const Eigen::Vector3d centre = CentreOf(rig);
  std::vector<TimedPose> truth, mapped;
  for (int k = 0; k < 20; ++k) {
    const Eigen::Vector2d p(0.2 + 0.09 * k, 0.3 + 0.05 * k);
    const Eigen::Vector2d q = ExactMap(rig, rig.ProjectAt(p, 0.10), 0.15);
    truth.push_back({0.1 * k, p.x(), p.y(), 0.2 * k - 1.0});
    mapped.push_back({0.1 * k, q.x(), q.y(), 0.2 * k - 1.0});
  }
  const Trajectory corrected = CorrectLedHeight(Trajectory(mapped, true), 0.10, 0.15, centre);
  ASSERT_TRUE(corrected.has_heading());
  for (std::size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT((corrected.poses()[i].position() - truth[i].position()).norm(), 1e-9) << i;
    EXPECT_EQ(corrected.poses()[i].theta_rad, truth[i].theta_rad) << i;
    EXPECT_EQ(corrected.poses()[i].t_s, truth[i].t_s) << i;
  }
}

TEST(LedHeight, EqualHeightsOrParallelRaysGiveNoCentre) {
  const test::SyntheticRig rig = Rig();
  const FloorCalibrationResult a = CalibrateFloor(Table(rig, 0.1), {});
  std::string why;
  EXPECT_FALSE(EstimateCameraCentre(a.chosen.model, 0.1, a.chosen.model, 0.1, {{100, 100}, {300, 200}}, &why));
  EXPECT_NE(why.find("equal"), std::string::npos) << why;
  // The same model at two heights: every ray is vertical (an orthographic camera), no centre.
  EXPECT_FALSE(
      EstimateCameraCentre(a.chosen.model, 0.1, a.chosen.model, 0.3, {{100, 100}, {300, 200}, {500, 400}}, &why));
  EXPECT_NE(why.find("parallel"), std::string::npos) << why;
}

}  // namespace
}  // namespace navcal::core
