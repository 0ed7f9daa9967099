// CALIB.yaml as a user may hand it over: written by hand or by another tool, with numbers that
// must stay within physical sense (docs/reliability.md).
#include "tools/io/calibration_file.hpp"

#include <string>

#include <gtest/gtest.h>

#include "core/base/error.hpp"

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

}  // namespace
}  // namespace navcal::tools
