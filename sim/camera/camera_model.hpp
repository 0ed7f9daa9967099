#pragma once

#include <optional>

#include <opencv2/core/matx.hpp>
#include <opencv2/core/types.hpp>

#include "sim/camera/camera_config.hpp"
#include "sim/camera/lens.hpp"

namespace navcal::sim {

/// The camera's geometry: its pose above the floor and its lens. The one projection every
/// renderer pass and every test's ground truth goes through.
///
/// Camera frame (OpenCV): x right, y down, z along the optical axis. At zero yaw and tilt the
/// camera looks straight down: camera x = floor x, camera y = floor -y, camera z = floor -z.
/// floor_from_camera = Rz(yaw) * R_down * Rx(pitch) * Ry(roll).
class CameraModel {
 public:
  explicit CameraModel(const CameraConfig& config);

  /// The exact distorted pixel of a point at `height_m` above the floor point `point_in_floor_m`
  /// (metres), or nullopt if it is behind the camera, outside the lens' valid field, or outside the
  /// image (more than half a pixel beyond the border pixels).
  std::optional<cv::Point2d> ProjectToImage(const cv::Point2d& point_in_floor_m, double height_m) const;
  /// The same for a point in the floor frame given as (x, y, z) metres, without the image bound check.
  std::optional<cv::Point2d> ProjectPoint(const cv::Vec3d& point_in_floor_m) const;
  /// Direction (floor frame, not normalised, camera z component 1) of the ray through a pixel.
  std::optional<cv::Vec3d> RayInFloor(const cv::Point2d& pixel) const;
  /// The point at `height_m` above the floor seen at `pixel`, floor metres.
  std::optional<cv::Point2d> FloorFromPixel(const cv::Point2d& pixel, double height_m) const;

  /// The optical centre in the floor frame, metres.
  const cv::Vec3d& centre_in_floor() const { return centre_in_floor_; }
  const cv::Matx33d& floor_from_camera() const { return floor_from_camera_; }
  const Lens& lens() const { return lens_; }
  const CameraConfig& config() const { return config_; }
  int width() const { return config_.width_px; }
  int height() const { return config_.height_px; }

 private:
  CameraConfig config_;
  Lens lens_;
  cv::Matx33d floor_from_camera_;
  cv::Vec3d centre_in_floor_;
  double max_normalized_radius_ = 10.0;  ///< beyond it the distortion polynomial may fold back
};

}  // namespace navcal::sim
