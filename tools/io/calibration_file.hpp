#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::tools {

/// A calibration as stored in CALIB.yaml (docs/calibration.md): the chosen pixel -> floor model,
/// the convex hull of the reference pixels, and the fit statistics.
struct CalibrationFile {
  core::FloorModel model;
  std::vector<Eigen::Vector2d> hull_px;  ///< convex hull of the inlier reference pixels
  std::optional<Eigen::Vector2i> image_size_px;
  std::string source;       ///< the reference table it was fitted to
  std::string created_utc;  ///< ISO 8601
  int points = 0;
  int inliers = 0;
  std::vector<std::string> outliers;
  double fit_rms_mm = 0.0;
  double loo_rms_mm = 0.0;
  double condition_number = 0.0;

  /// True when a pixel lies inside the hull of the reference points (no extrapolation).
  bool Inside(const Eigen::Vector2d& pixel) const { return core::InsideHull(hull_px, pixel); }
};

/// The file contents for a calibration result.
CalibrationFile MakeCalibrationFile(const core::FloorCalibrationResult& result, const std::string& source,
                                    std::optional<Eigen::Vector2i> image_size_px);
/// Writes CALIB.yaml atomically.
void WriteCalibrationFile(const std::string& path, const CalibrationFile& calibration);
/// Reads and checks CALIB.yaml; any problem is a core::InputError naming the file and field,
/// including a number beyond its range of physical sense (docs/reliability.md): coefficients and
/// statistics in mm within +-1e6, pixels within +-1e5, distortion within +-1e3.
CalibrationFile ReadCalibrationFile(const std::string& path);
/// The same for the text of a CALIB.yaml; `path` names it in messages.
CalibrationFile ParseCalibrationFile(const std::string& text, const std::string& path);

}  // namespace navcal::tools
