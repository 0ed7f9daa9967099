#include "core/calibration/radial_floor_model.hpp"

#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "core/base/levenberg_marquardt.hpp"

namespace navcal::core {
namespace {

std::vector<Eigen::Vector2d> PixelGrid(int columns, int rows) {
  std::vector<Eigen::Vector2d> pixels;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      pixels.emplace_back(30.0 + 580.0 * c / (columns - 1), 25.0 + 430.0 * r / (rows - 1));
    }
  }
  return pixels;
}

// A model of every shape with parameters of realistic size (a 640 x 480 image over ~2 x 1.5 m).
RadialFloorModel Truth(LensTerms lens, int correction_order, const std::vector<Eigen::Vector2d>& pixels) {
  RadialFloorModel m;
  m.normalization = PixelNormalization::FromPixels(pixels);
  m.lens = lens;
  m.correction_order = correction_order;
  m.k1 = 0.08;
  m.k2 = 0.01;
  if (lens == LensTerms::kBrown5) {
    m.k3 = -0.004;
    m.p1 = 0.003;
    m.p2 = -0.002;
  }
  m.centre_px = {326.0, 236.0};
  m.floor_from_undistorted << 1.10, 0.01, 1.12, -0.008, 1.09, 0.81, 0.004, -0.006, 1.0;
  m.correction = Eigen::MatrixX2d::Zero(m.CorrectionTermCount(), 2);
  for (Eigen::Index i = 0; i < m.correction.rows(); ++i) {
    m.correction(i, 0) = 0.002 / static_cast<double>(i + 1);
    m.correction(i, 1) = -0.001 / static_cast<double>(i + 2);
  }
  return m;
}

TEST(RadialFloorModel, ParametersRoundTrip) {
  const auto pixels = PixelGrid(8, 6);
  for (LensTerms lens : {LensTerms::kRadial2, LensTerms::kBrown5}) {
    for (int q : {0, 2, 3, 4}) {
      const RadialFloorModel truth = Truth(lens, q, pixels);
      RadialFloorModel copy = truth;
      copy.SetParameters(truth.Parameters());
      EXPECT_EQ(truth.Parameters(), copy.Parameters()) << truth.Name();
      EXPECT_EQ(truth.Parameters().size(), truth.ParameterCount()) << truth.Name();
    }
  }
  EXPECT_EQ(Truth(LensTerms::kRadial2, 0, pixels).ParameterCount(), 12);
  EXPECT_EQ(Truth(LensTerms::kBrown5, 3, pixels).ParameterCount(), 15 + 2 * 7);
  EXPECT_EQ(Truth(LensTerms::kBrown5, 3, pixels).Name(), "radial5+poly3");
}

TEST(RadialFloorModel, AnalyticJacobianEqualsCentralDifferences) {
  const auto pixels = PixelGrid(5, 4);
  for (LensTerms lens : {LensTerms::kRadial2, LensTerms::kBrown5}) {
    for (int q : {0, 2, 4}) {
      const RadialFloorModel truth = Truth(lens, q, pixels);
      SCOPED_TRACE(truth.Name());
      for (const auto& p : pixels) {
        Eigen::Matrix<double, 2, Eigen::Dynamic> analytic;
        truth.Map(p, &analytic);
        const ResidualFunction map = [&](const Eigen::VectorXd& theta) {
          RadialFloorModel m = truth;
          m.SetParameters(theta);
          return Eigen::VectorXd(m.Map(p));
        };
        const Eigen::MatrixXd numeric = NumericalJacobian(map, truth.Parameters(), 1e-6);
        // Central differences with a relative step of 1e-6 are good to ~1e-9 of the derivative's
        // scale (about 1 m per unit parameter, 1e-3 m per pixel of centre).
        EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-7) << "at " << p.transpose();
      }
    }
  }
}

TEST(RadialFloorModel, RecoversKnownParametersOfEveryLensShape) {
  const auto pixels = PixelGrid(10, 8);
  for (LensTerms lens : {LensTerms::kRadial2, LensTerms::kBrown5}) {
    const RadialFloorModel truth = Truth(lens, 0, pixels);
    SCOPED_TRACE(truth.Name());
    std::vector<Eigen::Vector2d> floor;
    for (const auto& p : pixels) floor.push_back(truth.Map(p));
    const auto fit = FitRadialFloorModel(pixels, floor, lens);
    ASSERT_TRUE(fit);
    EXPECT_TRUE(fit->converged);
    const RadialFloorModel& m = fit->model;
    // Noise-free data; the weak centre prior (1 mm per half image) pulls the solution off the truth.
    // With tangential terms the centre and p1, p2 nearly trade off (a shifted centre looks like
    // decentring), so the pull is larger there: 0.013 px of centre, 3e-6 in p1, p2, 0.6 um on the floor.
    const bool brown = lens == LensTerms::kBrown5;
    EXPECT_NEAR(m.k1, truth.k1, 1e-5);
    EXPECT_NEAR(m.k2, truth.k2, 1e-5);
    EXPECT_NEAR(m.k3, truth.k3, 1e-5);
    EXPECT_NEAR(m.p1, truth.p1, 1e-5);
    EXPECT_NEAR(m.p2, truth.p2, 1e-5);
    EXPECT_LT((m.centre_px - truth.centre_px).norm(), brown ? 0.05 : 1e-2);
    EXPECT_LT((m.floor_from_undistorted - truth.floor_from_undistorted).cwiseAbs().maxCoeff(), 1e-5);
    double worst = 0.0;
    for (std::size_t i = 0; i < pixels.size(); ++i) worst = std::max(worst, (m.Map(pixels[i]) - floor[i]).norm());
    EXPECT_LT(worst, brown ? 2e-6 : 1e-7);
  }
}

TEST(RadialFloorModel, ACorrectionTakesWhatTheLensTermsCannotFollow) {
  // Floor positions made by a radial5 model plus a cubic correction: radial5 alone leaves the
  // correction (~2 mm), radial5+poly3 started from it fits to rounding.
  const auto pixels = PixelGrid(10, 8);
  const RadialFloorModel truth = Truth(LensTerms::kBrown5, 3, pixels);
  std::vector<Eigen::Vector2d> floor;
  for (const auto& p : pixels) floor.push_back(truth.Map(p));
  const auto plain = FitRadialFloorModel(pixels, floor, LensTerms::kBrown5);
  ASSERT_TRUE(plain);
  const auto hybrid = FitRadialFloorModel(pixels, floor, LensTerms::kBrown5, 3, &plain->model);
  ASSERT_TRUE(hybrid);
  double plain_worst = 0.0, hybrid_worst = 0.0;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    plain_worst = std::max(plain_worst, (plain->model.Map(pixels[i]) - floor[i]).norm());
    hybrid_worst = std::max(hybrid_worst, (hybrid->model.Map(pixels[i]) - floor[i]).norm());
  }
  EXPECT_GT(plain_worst, 1e-4);
  // The lens part stays as radial5 fitted it (which absorbed some of the correction), so the
  // correction cannot restore the truth exactly, only take a good part of what is left.
  std::printf("radial5 leaves %.3g m, radial5+poly3 %.3g m\n", plain_worst, hybrid_worst);
  EXPECT_LT(hybrid_worst, 0.6 * plain_worst);
}

TEST(RadialFloorModel, TooFewOrCollinearPointsGiveNoFit) {
  std::vector<Eigen::Vector2d> pixels = PixelGrid(3, 2), floor;
  for (const auto& p : pixels) floor.push_back(p / 300.0);
  EXPECT_FALSE(FitRadialFloorModel(pixels, floor)) << "6 points";
  std::vector<Eigen::Vector2d> line, line_floor;
  for (int i = 0; i < 12; ++i) {
    line.emplace_back(10.0 * i, 5.0 * i);
    line_floor.emplace_back(0.03 * i, 0.015 * i);
  }
  EXPECT_FALSE(FitRadialFloorModel(line, line_floor)) << "collinear";
}

}  // namespace
}  // namespace navcal::core
