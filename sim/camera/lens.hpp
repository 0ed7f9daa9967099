#pragma once

#include <optional>

#include <opencv2/core/types.hpp>

#include "sim/camera/camera_config.hpp"

namespace navcal::sim {

/// The lens and sensor geometry of the OpenCV 14-parameter model (without the rational terms):
/// normalised ideal coordinates (x/z, y/z in the camera frame) -> Brown-Conrady radial and
/// tangential terms -> thin prism -> sensor tilt (OpenCV's tauX, tauY projection) -> intrinsics.
/// Pixels follow the OpenCV convention (the centre of the top-left pixel is (0, 0)); nothing is
/// normalised by the image size and there is no half-pixel shift, so
/// `PixelFromNormalized` agrees with cv::projectPoints.
class Lens {
 public:
  explicit Lens(const LensConfig& config);

  /// The distorted pixel of an ideal normalised point (x/z, y/z).
  cv::Point2d PixelFromNormalized(const cv::Point2d& xy) const;
  /// The ideal normalised point that lands on `pixel` (Newton iteration on the forward model), or
  /// nullopt when it does not converge (far outside the valid field of the lens).
  /// `guess`, if given, starts the iteration (a neighbour's solution halves the work).
  std::optional<cv::Point2d> NormalizedFromPixel(const cv::Point2d& pixel,
                                                 std::optional<cv::Point2d> guess = std::nullopt) const;

  /// Ideal pinhole pixel (same fx, fy, cx, cy, skew, no distortion) -> distorted pixel.
  cv::Point2d Distort(const cv::Point2d& ideal_px) const;
  /// Distorted pixel -> ideal pinhole pixel; the inverse of Distort to < 1e-6 px where it converges.
  std::optional<cv::Point2d> Undistort(const cv::Point2d& distorted_px) const;

  const LensConfig& config() const { return config_; }

 private:
  /// Distortion in the normalised plane (everything except the intrinsics).
  cv::Point2d DistortNormalized(const cv::Point2d& xy) const;
  cv::Point2d IdealPixel(const cv::Point2d& xy) const;
  cv::Point2d IdealNormalized(const cv::Point2d& ideal_px) const;

  LensConfig config_;
  double tilt_[3][3];  ///< OpenCV's matTilt = matProjZ * matRotY * matRotX
};

}  // namespace navcal::sim
