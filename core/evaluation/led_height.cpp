#include "core/evaluation/led_height.hpp"

#include <cmath>

#include <Eigen/Dense>

namespace navcal::core {

// A pinhole camera maps every point of one ray to one pixel, whatever its tilt, and the lens bends
// rays only inside the lens, so all rays of the floor model pass through the centre of
// projection C. The model maps a pixel to the ray's point p_c at the calibration height h_c; the
// LED at height h seen at that pixel is the ray's point at h:
//   p_h = C_xy + (p_c - C_xy) (C_z - h) / (C_z - h_c).
Eigen::Vector2d CorrectLedHeight(const Eigen::Vector2d& mapped_m, double led_height_m, double calibration_height_m,
                                 const Eigen::Vector3d& camera_centre_m) {
  const Eigen::Vector2d nadir = camera_centre_m.head<2>();
  const double scale = (camera_centre_m.z() - led_height_m) / (camera_centre_m.z() - calibration_height_m);
  return nadir + (mapped_m - nadir) * scale;
}

Trajectory CorrectLedHeight(const Trajectory& track, double led_height_m, double calibration_height_m,
                            const Eigen::Vector3d& camera_centre_m) {
  std::vector<TimedPose> poses = track.poses();
  for (auto& p : poses) {
    const Eigen::Vector2d q =
        CorrectLedHeight(Eigen::Vector2d(p.x_m, p.y_m), led_height_m, calibration_height_m, camera_centre_m);
    p.x_m = q.x();
    p.y_m = q.y();
  }
  return Trajectory(std::move(poses), track.has_heading());
}

// The point x closest to lines (a_i, unit d_i) minimises sum |(I - d_i d_i^T)(x - a_i)|^2:
//   [sum (I - d_i d_i^T)] x = sum (I - d_i d_i^T) a_i.
// The matrix is singular when the rays are parallel (then no point is closest).
std::optional<CameraCentreEstimate> EstimateCameraCentre(const FloorModel& at_h1, double h1_m, const FloorModel& at_h2,
                                                         double h2_m, const std::vector<Eigen::Vector2d>& pixels,
                                                         std::string* why) {
  auto fail = [why](const std::string& reason) -> std::optional<CameraCentreEstimate> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!(std::abs(h2_m - h1_m) > 1e-9)) return fail("camera centre: the two calibration heights are equal");
  if (pixels.size() < 2) return fail("camera centre: fewer than 2 pixels");
  std::vector<Eigen::Vector3d> origins, directions;
  Eigen::Matrix3d normal = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (const auto& px : pixels) {
    const Eigen::Vector2d p1 = at_h1.Map(px), p2 = at_h2.Map(px);
    const Eigen::Vector3d a(p1.x(), p1.y(), h1_m), b(p2.x(), p2.y(), h2_m);
    const Eigen::Vector3d d = (b - a).normalized();
    if (!d.allFinite()) continue;
    const Eigen::Matrix3d projector = Eigen::Matrix3d::Identity() - d * d.transpose();
    normal += projector;
    rhs += projector * a;
    origins.push_back(a);
    directions.push_back(d);
  }
  if (origins.size() < 2) return fail("camera centre: fewer than 2 usable rays");
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(normal);
  // The smallest eigenvalue is the spread of the rays' directions across its axis: about the
  // square of the angle the rays span. Below 1e-10 of the largest the rays are parallel.
  if (!(eigen.eigenvalues()(0) > 1e-10 * eigen.eigenvalues()(2)))
    return fail("camera centre: the rays are parallel (no point where they meet)");
  CameraCentreEstimate out;
  out.centre_m = normal.ldlt().solve(rhs);
  double sum = 0.0;
  for (std::size_t i = 0; i < origins.size(); ++i) {
    const Eigen::Vector3d r = out.centre_m - origins[i];
    sum += (r - directions[i] * directions[i].dot(r)).squaredNorm();
  }
  out.rays = origins.size();
  out.rms_miss_m = std::sqrt(sum / static_cast<double>(origins.size()));
  return out;
}

}  // namespace navcal::core
