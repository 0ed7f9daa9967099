// The draws of a floor model's error against what refitting with fresh tape noise really does:
// many calibrations of one rig whose pixel -> floor map is an exact order-2 polynomial, so that
// the least-squares theory behind sigma^2 C holds; the error of each refit at fixed pixels is the
// truth the draws of one fit must reproduce (spread at each pixel, correlation between pixels).
#include "core/calibration/floor_model_draws.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/sanitized.hpp"

namespace navcal::core {
namespace {

Eigen::Vector2d QuadraticTrueFloor(const Eigen::Vector2d& px) {
  const double u = px.x() / 640.0, v = px.y() / 480.0;
  return {0.1 + 2.0 * u + 0.05 * u * u - 0.03 * u * v, 0.2 + 1.4 * v + 0.04 * v * v + 0.02 * u * u};
}

FloorModel Calibrate(std::mt19937_64& rng, double tape_sigma_m) {
  std::normal_distribution<double> n(0.0, tape_sigma_m);
  std::vector<ReferencePoint> points;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 6; ++c) {
      const Eigen::Vector2d px(60.0 + 104.0 * c, 80.0 + 160.0 * r);
      points.push_back(
          {std::to_string(points.size() + 1), px, QuadraticTrueFloor(px) + Eigen::Vector2d(n(rng), n(rng))});
    }
  FloorCalibrationConfig config;
  const ModelFit fit = FitPolynomialOrder(points, 2, config);
  EXPECT_TRUE(fit.supported) << fit.note;
  return fit.model;
}

TEST(FloorModelErrorDraws, SpreadAndCorrelationAreThoseOfRefittingWithFreshNoise) {
  constexpr double kTape = 0.001;
  const std::vector<Eigen::Vector2d> pixels = {{320, 240}, {330, 245}, {600, 60}, {40, 450}};
  std::mt19937_64 rng(5);
  // The truth: 2000 calibrations, the error of each at the pixels.
  constexpr int kFits = 2000;
  std::vector<std::vector<Eigen::Vector2d>> refit(pixels.size());
  double sigma_sum = 0.0;
  for (int k = 0; k < kFits; ++k) {
    const FloorModel m = Calibrate(rng, kTape);
    sigma_sum += m.sigma_m;
    for (std::size_t i = 0; i < pixels.size(); ++i)
      refit[i].push_back(m.Map(pixels[i]) - QuadraticTrueFloor(pixels[i]));
  }
  // The draws of one calibration.
  const FloorModel one = Calibrate(rng, kTape);
  const FloorModelErrorDraws draws(one, pixels);
  ASSERT_TRUE(draws.Valid());
  std::vector<std::vector<Eigen::Vector2d>> drawn(pixels.size());
  std::mt19937_64 draw_rng(9);
  for (int k = 0; k < kFits; ++k) {
    const auto d = draws.Draw(static_cast<std::size_t>(k), draw_rng);
    for (std::size_t i = 0; i < pixels.size(); ++i) drawn[i].push_back(d[i]);
  }
  const auto sd_x = [](const std::vector<Eigen::Vector2d>& e) {
    double mean = 0.0, var = 0.0;
    for (const auto& v : e) mean += v.x();
    mean /= static_cast<double>(e.size());
    for (const auto& v : e) var += (v.x() - mean) * (v.x() - mean);
    return std::sqrt(var / static_cast<double>(e.size() - 1));
  };
  const auto correlation_x = [](const std::vector<Eigen::Vector2d>& a, const std::vector<Eigen::Vector2d>& b) {
    double sab = 0.0, saa = 0.0, sbb = 0.0;
    for (std::size_t k = 0; k < a.size(); ++k)
      sab += a[k].x() * b[k].x(), saa += a[k].x() * a[k].x(), sbb += b[k].x() * b[k].x();
    return sab / std::sqrt(saa * sbb);
  };
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    SCOPED_TRACE("pixel " + std::to_string(i));
    // One fit's sigma comes from 18 points and 6 coefficients per axis (24 degrees of freedom
    // pooled): it is within ~15 % of kTape; 2000 samples add ~3 % to each spread.
    // The draws scale with this one fit's sigma (an estimate from 24 degrees of freedom, within
    // ~30 % of the tape's); divided by it, they must match the refits to the sampling error of
    // 2000 samples each (~3 %, both sides).
    EXPECT_NEAR(sd_x(drawn[i]) / sd_x(refit[i]) * kTape / one.sigma_m, 1.0, 0.08);
  }
  // sigma itself: on average the tape's noise (its estimate is unbiased in variance; the mean
  // of the root is ~1 % low at 24 degrees of freedom).
  EXPECT_NEAR(sigma_sum / kFits / kTape, 1.0, 0.04);
  // Neighbouring pixels share nearly all their error, distant ones much less; the draws too.
  EXPECT_GT(correlation_x(refit[0], refit[1]), 0.95);
  EXPECT_NEAR(correlation_x(drawn[0], drawn[1]), correlation_x(refit[0], refit[1]), 0.05);
  EXPECT_NEAR(correlation_x(drawn[2], drawn[3]), correlation_x(refit[2], refit[3]), 0.1);
}

// The draws of a model with refits, per pixel: one error per refit.
std::vector<std::vector<Eigen::Vector2d>> EveryRefitDraw(const FloorModelErrorDraws& draws, std::size_t pixels) {
  std::vector<std::vector<Eigen::Vector2d>> drawn(pixels);
  std::mt19937_64 unused(1);  // refits need no random numbers
  for (std::size_t k = 0; k < draws.Count(); ++k) {
    const auto d = draws.Draw(k, unused);
    for (std::size_t i = 0; i < pixels; ++i) drawn[i].push_back(d[i]);
  }
  return drawn;
}

// Sample standard deviation of one axis of a set of errors.
double Spread(const std::vector<Eigen::Vector2d>& e, int axis) {
  double mean = 0.0, var = 0.0;
  for (const auto& v : e) mean += v[axis];
  mean /= static_cast<double>(e.size());
  for (const auto& v : e) var += (v[axis] - mean) * (v[axis] - mean);
  return std::sqrt(var / static_cast<double>(e.size() - 1));
}

// A rig whose pixel -> floor map is an exact radial model (barrel k1, k2 and a tilted plane, as
// the simulated camera over the paper's field), calibrated from the paper's 6 x 3 grid.
RadialFloorModel TrueRadial() {
  RadialFloorModel m;
  m.normalization = {320.0, 240.0, 320.0};
  m.floor_from_undistorted << 0.78, 0.01, 1.12, 0.006, -0.77, 0.87, -0.0013, 0.0012, 1.0;
  m.k1 = 0.08;
  m.k2 = 0.01;
  m.centre_px = {326.0, 236.0};
  return m;
}

FloorModel CalibrateRadial(std::mt19937_64& rng, double tape_sigma_m, int refits = 0) {
  std::normal_distribution<double> n(0.0, tape_sigma_m);
  const RadialFloorModel truth = TrueRadial();
  std::vector<ReferencePoint> points;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 6; ++c) {
      const Eigen::Vector2d px(90.0 + 95.0 * c, 100.0 + 140.0 * r);
      points.push_back({std::to_string(points.size() + 1), px, truth.Map(px) + Eigen::Vector2d(n(rng), n(rng))});
    }
  const ModelFit fit = FitRadial(points, LensTerms::kRadial2, 0);
  EXPECT_TRUE(fit.supported) << fit.note;
  FloorModel model = fit.model;
  if (refits == 0) return model;
  std::vector<Eigen::Vector2d> pixels;
  for (const auto& p : points) pixels.push_back(p.pixel_in_image);
  model.refit_deltas = RefitDeltas({&model}, model.sigma_m, pixels, refits).front();
  return model;
}

TEST(FloorModelErrorDraws, RadialRefitsSpreadAsFreshCalibrationsDo) {
  // The refits of one calibration are its draws: their spread at a pixel must be what calibrating
  // the rig again with fresh tape noise gives (there, around the truth; here, around one fit).
  constexpr double kTape = 0.001;
  const std::vector<Eigen::Vector2d> pixels = {{320, 240}, {330, 245}, {100, 100}, {560, 380}, {40, 450}};
  const RadialFloorModel truth = TrueRadial();
  std::mt19937_64 rng(7);
  constexpr int kFits = 400;
  std::vector<std::vector<Eigen::Vector2d>> refit(pixels.size());
  for (int k = 0; k < kFits; ++k) {
    const FloorModel m = CalibrateRadial(rng, kTape);
    for (std::size_t i = 0; i < pixels.size(); ++i) refit[i].push_back(m.Map(pixels[i]) - truth.Map(pixels[i]));
  }
  const FloorModel one = CalibrateRadial(rng, kTape, 400);
  ASSERT_EQ(one.refit_deltas.rows(), 400);  // every refit of a mild lens converges
  const FloorModelErrorDraws draws(one, pixels);
  ASSERT_TRUE(draws.Valid());
  ASSERT_EQ(draws.Count(), 400U);
  const auto drawn = EveryRefitDraw(draws, pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    for (int axis = 0; axis < 2; ++axis) {
      SCOPED_TRACE("pixel " + std::to_string(i) + " axis " + std::to_string(axis));
      // Divided by this fit's sigma (the refits' noise), the spreads must agree to the sampling
      // error of 400 samples each (~3.5 % per spread, ~5 % for the ratio: 0.15 is 3 of those).
      const double ratio = Spread(drawn[i], axis) / Spread(refit[i], axis) * kTape / one.sigma_m;
      std::printf("pixel %zu axis %d: refits / fresh calibrations %.3f\n", i, axis, ratio);
      EXPECT_NEAR(ratio, 1.0, 0.15);
    }
  }
}

TEST(FloorModelErrorDraws, ABlendsDrawsSpreadAsFreshCalibrationsDo) {
  // 150 whole calibrations for a statistical figure: 30 s under AddressSanitizer, where the blend's
  // code paths are run by CalibrationFile.ABlendKeepsItsPartsWeightsAndRefits and the tables of
  // floor_model_selection_test; the figure is the Release run's.
  if (test::kSanitized) GTEST_SKIP() << "statistical, Release only";
  // Model auto on the radial rig's 6 x 3 grid chooses a blend (stacking); its parts' refits share
  // their noise, so the blend's draws must spread as calibrating again with fresh tape noise does.
  // The fresh calibrations choose their own weights, the draws keep one calibration's: the
  // tolerance takes that in too.
  constexpr double kTape = 0.001;
  const std::vector<Eigen::Vector2d> pixels = {{320, 240}, {100, 100}, {560, 380}};
  const RadialFloorModel truth = TrueRadial();
  std::mt19937_64 rng(11);
  const auto calibrate = [&rng, &truth] {
    std::normal_distribution<double> n(0.0, kTape);
    std::vector<ReferencePoint> points;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 6; ++c) {
        const Eigen::Vector2d px(90.0 + 95.0 * c, 100.0 + 140.0 * r);
        points.push_back({std::to_string(points.size() + 1), px, truth.Map(px) + Eigen::Vector2d(n(rng), n(rng))});
      }
    return CalibrateFloor(points, FloorCalibrationConfig{}).chosen.model;
  };
  constexpr int kFits = 150;
  std::vector<std::vector<Eigen::Vector2d>> fresh(pixels.size());
  int blends = 0;
  for (int k = 0; k < kFits; ++k) {
    const FloorModel m = calibrate();
    blends += m.kind == FloorModelKind::kBlend ? 1 : 0;
    for (std::size_t i = 0; i < pixels.size(); ++i) fresh[i].push_back(m.Map(pixels[i]) - truth.Map(pixels[i]));
  }
  EXPECT_GT(blends, kFits / 2);
  FloorModel one = calibrate();
  while (one.kind != FloorModelKind::kBlend) one = calibrate();
  const FloorModelErrorDraws draws(one, pixels);
  ASSERT_TRUE(draws.Valid());
  ASSERT_EQ(draws.Count(), 40U);
  const auto drawn = EveryRefitDraw(draws, pixels.size());
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    for (int axis = 0; axis < 2; ++axis) {
      const double ratio = Spread(drawn[i], axis) / Spread(fresh[i], axis) * kTape / one.sigma_m;
      std::printf("blend, pixel %zu axis %d: draws / fresh calibrations %.3f\n", i, axis, ratio);
      // 40 draws and 150 calibrations: a ratio within ~13 % (one sampling error); 0.35 is about
      // three of them, which also takes in the weights' own variation between fresh calibrations
      // that the draws (one calibration's weights) do not have. Measured 0.88-1.12.
      EXPECT_NEAR(ratio, 1.0, 0.35);
    }
  }
}

TEST(FloorModelErrorDraws, RefitsThatMapNowhereAreNoDraws) {
  std::mt19937_64 rng(3);
  FloorModel m = CalibrateRadial(rng, 0.001, 10);
  m.refit_deltas.setConstant(std::numeric_limits<double>::quiet_NaN());
  const FloorModelErrorDraws draws(m, {{320.0, 240.0}});
  EXPECT_EQ(draws.Count(), 0U);  // no refit survives: the first-order draws of the covariance
  EXPECT_TRUE(draws.Valid());
}

TEST(FloorModelErrorDraws, AModelWithoutCovarianceGivesNoDraws) {
  FloorModel m;
  EXPECT_FALSE(FloorModelErrorDraws(m, {{1.0, 2.0}}).Valid());
}

}  // namespace
}  // namespace navcal::core
