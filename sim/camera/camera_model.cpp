#include "sim/camera/camera_model.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace navcal::sim {
namespace {

double Rad(double deg) { return deg * std::numbers::pi / 180.0; }

}  // namespace

CameraModel::CameraModel(const CameraConfig& config) : config_(config), lens_(config.lens) {
  const double cy = std::cos(Rad(config.yaw_deg)), sy = std::sin(Rad(config.yaw_deg));
  const double cp = std::cos(Rad(config.pitch_deg)), sp = std::sin(Rad(config.pitch_deg));
  const double cr = std::cos(Rad(config.roll_deg)), sr = std::sin(Rad(config.roll_deg));
  const cv::Matx33d rz(cy, -sy, 0, sy, cy, 0, 0, 0, 1);
  const cv::Matx33d down(1, 0, 0, 0, -1, 0, 0, 0, -1);
  const cv::Matx33d rx(1, 0, 0, 0, cp, -sp, 0, sp, cp);
  const cv::Matx33d ry(cr, 0, sr, 0, 1, 0, -sr, 0, cr);
  floor_from_camera_ = rz * down * rx * ry;
  centre_in_floor_ = {config.x_mm / 1000.0, config.y_mm / 1000.0, config.height_mm / 1000.0};
  // The valid field: 1.3 times the largest ideal radius seen on the image border. Beyond it a
  // barrel polynomial may fold back and map far-away points into the image.
  double r_max = 0.0;
  const int w = config.width_px, h = config.height_px;
  for (int i = 0; i <= 64; ++i) {
    const double a = i / 64.0;
    for (const cv::Point2d p : {cv::Point2d(a * (w - 1), -0.5), cv::Point2d(a * (w - 1), h - 0.5),
                                cv::Point2d(-0.5, a * (h - 1)), cv::Point2d(w - 0.5, a * (h - 1))}) {
      if (const auto xy = lens_.NormalizedFromPixel(p)) r_max = std::max(r_max, std::hypot(xy->x, xy->y));
    }
  }
  max_normalized_radius_ = r_max > 0.0 ? 1.3 * r_max : 10.0;
}

std::optional<cv::Point2d> CameraModel::ProjectPoint(const cv::Vec3d& point_in_floor_m) const {
  const cv::Vec3d p = floor_from_camera_.t() * (point_in_floor_m - centre_in_floor_);
  if (p[2] <= 1e-9) return std::nullopt;
  const cv::Point2d xy(p[0] / p[2], p[1] / p[2]);
  if (std::hypot(xy.x, xy.y) > max_normalized_radius_) return std::nullopt;
  return lens_.PixelFromNormalized(xy);
}

std::optional<cv::Point2d> CameraModel::ProjectToImage(const cv::Point2d& point_in_floor_m, double height_m) const {
  const auto px = ProjectPoint({point_in_floor_m.x, point_in_floor_m.y, height_m});
  if (!px) return std::nullopt;
  if (px->x < -0.5 || px->y < -0.5 || px->x > width() - 0.5 || px->y > height() - 0.5) return std::nullopt;
  return px;
}

std::optional<cv::Vec3d> CameraModel::RayInFloor(const cv::Point2d& pixel) const {
  const auto xy = lens_.NormalizedFromPixel(pixel);
  if (!xy) return std::nullopt;
  return floor_from_camera_ * cv::Vec3d(xy->x, xy->y, 1.0);
}

std::optional<cv::Point2d> CameraModel::FloorFromPixel(const cv::Point2d& pixel, double height_m) const {
  const auto ray = RayInFloor(pixel);
  if (!ray || (*ray)[2] >= -1e-12) return std::nullopt;
  const double s = (height_m - centre_in_floor_[2]) / (*ray)[2];
  if (s <= 0.0) return std::nullopt;
  return cv::Point2d(centre_in_floor_[0] + s * (*ray)[0], centre_in_floor_[1] + s * (*ray)[1]);
}

}  // namespace navcal::sim
