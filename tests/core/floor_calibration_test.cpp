#include "core/calibration/floor_calibration.hpp"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "tests/core/synthetic_rig.hpp"

namespace navcal::core {
namespace {

using test::SyntheticRig;

// The paper's 6 x 3 reference grid, metres.
std::vector<Eigen::Vector2d> PaperGrid() {
  std::vector<Eigen::Vector2d> grid;
  for (double y : {0.472, 0.890, 1.259}) {
    for (double x : {0.330, 0.647, 0.964, 1.281, 1.598, 1.915}) grid.emplace_back(x, y);
  }
  return grid;
}

std::vector<Eigen::Vector2d> Grid(int columns, int rows) {
  std::vector<Eigen::Vector2d> grid;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) grid.emplace_back(0.2 + 1.8 * c / (columns - 1), 0.25 + 1.15 * r / (rows - 1));
  }
  return grid;
}

// Limits that judge nothing: the tests of the maths look at every fit.
FloorCalibrationConfig Lenient() {
  FloorCalibrationConfig config;
  config.max_condition_number = 1e12;
  config.max_hull_leverage = 1e12;
  return config;
}

// Reference points seen by the rig: exact pixels plus pixel noise; floor positions plus tape noise.
std::vector<ReferencePoint> Observe(const SyntheticRig& rig, const std::vector<Eigen::Vector2d>& floor,
                                    std::mt19937_64& rng, double pixel_sigma, double floor_sigma_m) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<ReferencePoint> points;
  for (std::size_t i = 0; i < floor.size(); ++i) {
    ReferencePoint p;
    p.id = std::to_string(i + 1);
    p.pixel_in_image = rig.Project(floor[i]) + pixel_sigma * Eigen::Vector2d(n(rng), n(rng));
    p.point_in_floor_m = floor[i] + floor_sigma_m * Eigen::Vector2d(n(rng), n(rng));
    points.push_back(p);
  }
  return points;
}

TEST(FloorPolynomial, RecoversARandomPolynomialOfEachOrderToRounding) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int order = 1; order <= 6; ++order) {
    SCOPED_TRACE("order " + std::to_string(order));
    const int terms = PolynomialTermCount(order);
    // Truth on pixel coordinates over the whole 640 x 480 image.
    std::vector<ReferencePoint> points;
    std::vector<Eigen::Vector2d> pixels;
    for (int i = 0; i < 3 * terms + 5; ++i) pixels.emplace_back(640.0 * u(rng), 480.0 * u(rng));
    FloorPolynomial truth;
    truth.order = order;
    truth.normalization = PixelNormalization::FromPixels(pixels);
    truth.coefficients = Eigen::MatrixX2d::Random(terms, 2);
    for (std::size_t i = 0; i < pixels.size(); ++i)
      points.push_back({std::to_string(i), pixels[i], truth.Map(pixels[i])});
    const ModelFit fit = FitPolynomialOrder(points, order, Lenient());
    ASSERT_TRUE(fit.supported) << fit.note;
    // Rounding: coefficients of order 1 on normalised coordinates, ~1e-16 relative; the SVD
    // loses a factor of the condition number (< 1e4 here thanks to normalisation).
    EXPECT_LT((fit.model.polynomial.coefficients - truth.coefficients).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_LT(fit.fit_rms_m, 1e-12);
    EXPECT_LT(fit.condition_number, 1e4) << "normalisation keeps order " << order << " well conditioned";
  }
}

TEST(FloorPolynomial, LeaveOneOutClosedFormEqualsRefitting) {
  std::mt19937_64 rng(3);
  SyntheticRig rig;
  const auto points = Observe(rig, Grid(6, 4), rng, 0.2, 0.001);
  const ModelFit fit = FitPolynomialOrder(points, 3, Lenient());
  ASSERT_TRUE(fit.supported);
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::vector<ReferencePoint> others = points;
    others.erase(others.begin() + static_cast<std::ptrdiff_t>(i));
    const ModelFit refit = FitPolynomialOrder(others, 3, Lenient());
    const Eigen::Vector2d brute = refit.model.Map(points[i].pixel_in_image) - points[i].point_in_floor_m;
    // The identity e_i / (1 - h_ii) is exact; only rounding separates the two.
    EXPECT_LT((brute - fit.loo_residuals_m[i]).norm(), 1e-9) << "point " << i;
  }
}

TEST(FloorCalibration, AutoOrderAndLeaveOneOutPredictHeldOutError) {
  // Monte Carlo: a lens with k1 = -0.2 and a slight tilt, a 7 x 5 grid, 1 mm tape noise, 0.15 px
  // centroid noise. The LOO RMS must predict the RMS error on 200 independent held-out points
  // (measured the same way) within 30%, averaged over seeds.
  SyntheticRig rig;
  rig.tilt_rad = 0.02;
  double ratio_sum = 0.0;
  const int seeds = 20;
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937_64 rng(100 + seed);
    const auto reference = Observe(rig, Grid(7, 5), rng, 0.15, 0.001);
    FloorCalibrationConfig config;
    config.model = FloorModelChoice::kPolynomial;
    const FloorCalibrationResult result = CalibrateFloor(reference, config);
    EXPECT_GE(result.chosen.order, 2) << "seed " << seed;
    EXPECT_LE(result.chosen.order, 6) << "seed " << seed;
    EXPECT_TRUE(result.outlier_ids.empty()) << "seed " << seed << " flagged " << result.outlier_ids.front();
    std::uniform_real_distribution<double> ux(0.25, 1.95), uy(0.30, 1.35);
    std::vector<Eigen::Vector2d> held;
    for (int i = 0; i < 200; ++i) held.emplace_back(ux(rng), uy(rng));
    const auto measured = Observe(rig, held, rng, 0.15, 0.001);
    double sum = 0.0;
    for (const auto& p : measured)
      sum += (result.chosen.model.Map(p.pixel_in_image) - p.point_in_floor_m).squaredNorm();
    ratio_sum += result.chosen.loo_rms_m / std::sqrt(sum / static_cast<double>(measured.size()));
  }
  const double mean_ratio = ratio_sum / seeds;
  RecordProperty("loo_over_heldout", std::to_string(mean_ratio));
  EXPECT_NEAR(mean_ratio, 1.0, 0.3);
}

TEST(FloorCalibration, CatchesOneGrossTypoAndFlagsNothingInCleanTables) {
  SyntheticRig rig;
  rig.k1 = -0.15;
  int clean_flags = 0;
  for (int seed = 0; seed < 30; ++seed) {
    std::mt19937_64 rng(500 + seed);
    // The laser rangefinder's +-2 mm, read as a 1 mm sigma; 0.1 px centroid noise.
    auto points = Observe(rig, PaperGrid(), rng, 0.1, 0.001);
    FloorCalibrationConfig config;
    config.model = FloorModelChoice::kPolynomial;
    config.order = 2;
    clean_flags += static_cast<int>(CalibrateFloor(points, config).outlier_ids.size());
    // Gross typos: 964 written as 914 (50 mm), and 964 as 1504 (540 mm).
    for (double typo : {0.050, 0.540}) {
      auto bad = points;
      bad[8].point_in_floor_m.x() += typo;
      const auto result = CalibrateFloor(bad, config);
      ASSERT_EQ(result.outlier_ids.size(), 1u) << "seed " << seed << " typo " << typo;
      EXPECT_EQ(result.outlier_ids[0], "9");
      EXPECT_TRUE(result.outlier[8]);
      EXPECT_NEAR(result.chosen.residuals_m[8].x(), -typo, 0.006);
    }
  }
  EXPECT_EQ(clean_flags, 0);
}

TEST(FloorCalibration, RadialBeatsOrderTwoOnALensAndAutoPicksIt) {
  // Radial distortion is odd in r: order 2 cannot absorb it, the radial model can.
  SyntheticRig rig;
  rig.k1 = -0.3;
  std::mt19937_64 rng(8);
  const auto points = Observe(rig, PaperGrid(), rng, 0.05, 0.0005);
  const FloorCalibrationResult result = CalibrateFloor(points, FloorCalibrationConfig{});
  ASSERT_TRUE(result.radial && result.radial->supported) << (result.radial ? result.radial->note : "none");
  EXPECT_LT(result.radial->loo_rms_m, 0.5 * result.orders[1].loo_rms_m);
  EXPECT_EQ(result.chosen.kind, FloorModelKind::kRadial);
  // The radial LOO identity is first order for a nonlinear model: compare with refitting.
  for (std::size_t i = 0; i < points.size(); i += 5) {
    auto others = points;
    others.erase(others.begin() + static_cast<std::ptrdiff_t>(i));
    const ModelFit refit = FitRadial(others);
    const Eigen::Vector2d brute = refit.model.Map(points[i].pixel_in_image) - points[i].point_in_floor_m;
    EXPECT_NEAR(brute.norm(), result.radial->loo_residuals_m[i].norm(), 0.25 * brute.norm() + 2e-4) << "point " << i;
  }
}

TEST(FloorCalibration, ThreeRowsCannotSupportOrderThreeInY) {
  SyntheticRig rig;
  std::mt19937_64 rng(1);
  const auto points = Observe(rig, PaperGrid(), rng, 0.1, 0.001);
  const FloorCalibrationResult result = CalibrateFloor(points, FloorCalibrationConfig{});
  for (int order = 3; order <= 4; ++order) {
    const ModelFit& fit = result.orders[order - 1];
    EXPECT_TRUE(!fit.supported || fit.ill_conditioned) << "order " << order;
    EXPECT_NE(fit.note.find("3 rows"), std::string::npos) << fit.note;
  }
  EXPECT_FALSE(result.orders[4].supported) << "order 5 has 21 terms for 18 points";
  EXPECT_TRUE(result.chosen.kind == FloorModelKind::kRadial || result.chosen.order <= 2);
}

TEST(FloorCalibration, StandardErrorGrowsOutsideThePoints) {
  SyntheticRig rig;
  std::mt19937_64 rng(2);
  const auto points = Observe(rig, Grid(6, 4), rng, 0.1, 0.001);
  FloorCalibrationConfig config;
  config.model = FloorModelChoice::kPolynomial;
  config.order = 2;
  const auto result = CalibrateFloor(points, config);
  const Eigen::Vector2d inside = result.chosen.model.StandardError(rig.Project({1.1, 0.8}));
  const Eigen::Vector2d outside = result.chosen.model.StandardError({5.0, 5.0});
  EXPECT_GT(inside.x(), 0.0);
  EXPECT_GT(outside.x(), 2.0 * inside.x());
  EXPECT_TRUE(InsideHull(result.hull_px, rig.Project({1.1, 0.8})));
  EXPECT_FALSE(InsideHull(result.hull_px, {5.0, 5.0}));
}

TEST(FloorCalibration, RejectsInputThatCannotGiveACalibration) {
  auto expect_error = [](const std::vector<ReferencePoint>& points, FloorCalibrationConfig config, const char* what) {
    try {
      CalibrateFloor(points, config);
      ADD_FAILURE() << "accepted: " << what;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    }
  };
  std::vector<ReferencePoint> line;
  for (int i = 0; i < 12; ++i) line.push_back({std::to_string(i), {10.0 * i, 50.0}, {0.1 * i, 0.0}});
  FloorCalibrationConfig order1;
  order1.order = 1;
  expect_error(line, order1, "collinear");
  const std::vector<ReferencePoint> four = {
      {"1", {1, 1}, {0, 0}}, {"2", {2, 5}, {0.01, 0}}, {"3", {3, 1}, {0, 0.01}}, {"4", {9, 9}, {0.02, 0.02}}};
  FloorCalibrationConfig order2;
  order2.order = 2;
  expect_error(four, order2, "needs at least 7");
  SyntheticRig rig;
  std::mt19937_64 rng(4);
  auto dup = Observe(rig, PaperGrid(), rng, 0.1, 0.001);
  dup[3].pixel_in_image = dup[2].pixel_in_image;
  expect_error(dup, order1, "same pixel");
  FloorCalibrationConfig order9;
  order9.order = 9;
  expect_error(dup, order9, "outside 1..8");
}

}  // namespace
}  // namespace navcal::core
