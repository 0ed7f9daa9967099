// CALIB.yaml as a user may hand it over: written by hand or by another tool, with numbers that
// must stay within physical sense (docs/reliability.md).
#include "tools/io/calibration_file.hpp"

#include <cstdint>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/calibration/floor_calibration.hpp"

namespace navcal::tools {
namespace {

// An order-1 calibration written by hand: x_mm = 1000 + 500 u, y_mm = 800 + 500 v.
std::string HandWritten(const std::string& x_mm) {
  return "navcal_calibration: 1\nmodel: poly\norder: 1\ncreated_utc: 2026-01-01T00:00:00Z\nsource: hand\n"
         "image_size_px: [640, 480]\nnormalization: {cx_px: 320, cy_px: 240, scale_px: 320}\n"
         "polynomial:\n  terms: [1, u, v]\n  x_mm: " +
         x_mm +
         "\n  y_mm: [800, 0, 500]\nuncertainty:\n  sigma_mm: 1.5\n  unscaled_covariance: []\n"
         "hull_px: [[0, 0], [640, 0], [640, 480], [0, 480]]\n"
         "statistics: {points: 4, inliers: 4, outliers: [], fit_rms_mm: 1, loo_rms_mm: 2, condition_number: 3}\n";
}

std::string MessageOf(const std::string& text) {
  try {
    ParseCalibrationFile(text, "calib.yaml");
  } catch (const core::InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(CalibrationFile, AHandWrittenFileMapsAsWritten) {
  const CalibrationFile c = ParseCalibrationFile(HandWritten("[1000, 500, 0]"), "calib.yaml");
  const Eigen::Vector2d floor_m = c.model.Map({640.0, 240.0});  // u = 1, v = 0
  EXPECT_NEAR(floor_m.x(), 1.5, 1e-12);
  EXPECT_NEAR(floor_m.y(), 0.8, 1e-12);
}

TEST(CalibrationFile, ACoefficientBeyondAKilometreIsBadInput) {
  // The issue's `map` with a 1e308 coefficient wrote 1e308: now the file is refused.
  EXPECT_EQ(MessageOf(HandWritten("[1e308, 500, 0]")),
            "calib.yaml: field 'x_mm': 1e308 is out of range [-1e+06, 1e+06]");
  EXPECT_EQ(MessageOf(HandWritten("[.nan, 500, 0]")), "calib.yaml: field 'x_mm': expected a number");
  std::string text = HandWritten("[1000, 500, 0]");
  text.replace(text.find("sigma_mm: 1.5"), 13, "sigma_mm: -1");
  EXPECT_EQ(MessageOf(text), "calib.yaml: field 'sigma_mm': -1 is out of range [0, 1e+06]");
  EXPECT_EQ(MessageOf("\x01\x02: [\x7f"), "calib.yaml:1: not a calibration file (YAML syntax error)");
}

// A radial calibration of a simulated-looking rig (a barrel lens over a tilted plane), made by
// core::CalibrateFloor as `navcal calibrate --model radial` makes it.
core::FloorCalibrationResult RadialCalibration(core::FloorModelChoice choice = core::FloorModelChoice::kRadial,
                                               std::uint64_t seed = 2) {
  core::RadialFloorModel truth;
  truth.normalization = {320.0, 240.0, 320.0};
  truth.floor_from_undistorted << 0.78, 0.01, 1.12, 0.006, -0.77, 0.87, -0.0013, 0.0012, 1.0;
  truth.k1 = 0.08;
  truth.k2 = 0.01;
  truth.centre_px = {326.0, 236.0};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> tape(0.0, 0.001);
  std::vector<core::ReferencePoint> points;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 6; ++c) {
      const Eigen::Vector2d px(90.0 + 95.0 * c, 100.0 + 140.0 * r);
      points.push_back(
          {"R" + std::to_string(points.size() + 1), px, truth.Map(px) + Eigen::Vector2d(tape(rng), tape(rng))});
    }
  core::FloorCalibrationConfig config;
  config.model = choice;
  return core::CalibrateFloor(points, config);
}

TEST(CalibrationFile, ARadialModelKeepsItsRefits) {
  // The refits are what `evaluate` draws the floor model's error from (core::FloorModelErrorDraws):
  // a file must carry them whole, to the last digit.
  const auto result = RadialCalibration();
  ASSERT_EQ(result.chosen.model.kind, core::FloorModelKind::kRadial);
  ASSERT_EQ(result.chosen.model.refit_deltas.rows(), 40);
  const std::string path = (std::filesystem::temp_directory_path() / "navcal_refits_calib.yaml").string();
  WriteCalibrationFile(path, MakeCalibrationFile(result, "test", Eigen::Vector2i(640, 480)));
  const CalibrationFile back = ReadCalibrationFile(path);
  std::filesystem::remove(path);
  EXPECT_EQ(back.model.refit_deltas, result.chosen.model.refit_deltas);
  // The homography is stored in millimetres: its last digit may round.
  EXPECT_LT((back.model.Map({100.0, 400.0}) - result.chosen.model.Map({100.0, 400.0})).norm(), 1e-12);
}

TEST(CalibrationFile, RefitsOfTheWrongShapeAreBadInput) {
  std::string text = HandWritten("[1000, 500, 0]");
  const std::string covariance = "  unscaled_covariance: []";
  text.replace(text.find(covariance), covariance.size(), "  unscaled_covariance: []\n  refit_deltas: [[1, 2]]");
  EXPECT_EQ(MessageOf(text), "calib.yaml: field 'refit_deltas': expected 6 numbers");  // order 1: 2 x 3 coefficients
  const std::string path = (std::filesystem::temp_directory_path() / "navcal_refits_calib2.yaml").string();
  WriteCalibrationFile(path, MakeCalibrationFile(RadialCalibration(), "test", Eigen::Vector2i(640, 480)));
  std::string radial = core::ReadTextFile(path);
  std::filesystem::remove(path);
  const auto at = radial.find("  refit_deltas:\n");
  ASSERT_NE(at, std::string::npos);
  radial.replace(at, 16, "  refit_deltas:\n    - [1, 2, 3]\n");  // a row of 3 where the model has 12 parameters
  EXPECT_NE(MessageOf(radial).find("calib.yaml: field 'refit_deltas'"), std::string::npos) << MessageOf(radial);
}

TEST(CalibrationFile, ABlendKeepsItsPartsWeightsAndRefits) {
  // Model auto blends when no single model explains the table best: the first seed of this rig
  // where that is so.
  core::FloorCalibrationResult result;
  for (std::uint64_t seed = 1; seed < 30 && result.chosen.model.kind != core::FloorModelKind::kBlend; ++seed)
    result = RadialCalibration(core::FloorModelChoice::kAuto, seed);
  const core::FloorModel& m = result.chosen.model;
  ASSERT_EQ(m.kind, core::FloorModelKind::kBlend) << m.Name();
  const std::string path = (std::filesystem::temp_directory_path() / "navcal_blend_calib.yaml").string();
  WriteCalibrationFile(path, MakeCalibrationFile(result, "test", Eigen::Vector2i(640, 480)));
  const std::string text = core::ReadTextFile(path);
  std::filesystem::remove(path);
  const CalibrationFile back = ParseCalibrationFile(text, "calib.yaml");
  ASSERT_EQ(back.model.kind, core::FloorModelKind::kBlend);
  ASSERT_EQ(back.model.parts.size(), m.parts.size());
  ASSERT_EQ(back.model.weights.size(), m.weights.size());
  for (std::size_t k = 0; k < m.weights.size(); ++k) EXPECT_NEAR(back.model.weights[k], m.weights[k], 1e-15);
  for (std::size_t k = 0; k < m.parts.size(); ++k) {
    EXPECT_EQ(back.model.parts[k].Name(), m.parts[k].Name());
    EXPECT_EQ(back.model.parts[k].refit_deltas, m.parts[k].refit_deltas);
  }
  for (const Eigen::Vector2d& px : {Eigen::Vector2d(100.0, 400.0), Eigen::Vector2d(320.0, 240.0)}) {
    EXPECT_LT((back.model.Map(px) - m.Map(px)).norm(), 1e-12);  // millimetres in the file: the last digit may round
    EXPECT_LT((back.model.StandardError(px) - m.StandardError(px)).norm(), 1e-12);
  }
  // Weights that do not sum to 1 are no blend.
  std::string bad = text;
  const auto at = bad.find("weight: ") + 8;
  bad.replace(at, bad.find('\n', at) - at, "0");  // the first part's weight (at least kMinBlendWeight) set to 0
  EXPECT_EQ(MessageOf(bad), "calib.yaml: field 'blend': the weights must sum to 1");
}

}  // namespace
}  // namespace navcal::tools
