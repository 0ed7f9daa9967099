#pragma once

#include <cmath>

#include <Eigen/Core>

namespace navcal::test {

/// A downward-looking pinhole camera with Brown-Conrady distortion (radial k1..k3, tangential
/// p1, p2) and thin-prism terms s1, s3 (beyond what Brown-Conrady models), for calibration tests:
/// floor point (metres, at marker height already folded in) -> pixel. Deliberately independent of
/// sim/ and of core's models so that core tests need no simulator and test no formula with itself.
struct SyntheticRig {
  double height_m = 2.644;  ///< camera above the plane of the points
  double focal_px = 760.0;
  Eigen::Vector2d principal_px{320.0, 240.0};
  Eigen::Vector2d centre_in_floor_m{1.115, 0.815};  ///< floor point on the optical axis
  double k1 = -0.2;
  double k2 = 0.0;
  double k3 = 0.0;
  double p1 = 0.0;  ///< tangential (decentring)
  double p2 = 0.0;
  double s1 = 0.0;  ///< thin prism: x += s1 r^2
  double s3 = 0.0;  ///< thin prism: y += s3 r^2
  double anamorphic =
      0.0;  ///< x alone stretched by (1 + anamorphic r^2): no rotationally symmetric lens model follows it
  double tilt_rad = 0.0;  ///< rotation about the image x axis (pitch)

  Eigen::Vector2d Project(const Eigen::Vector2d& point_in_floor_m) const { return ProjectAt(point_in_floor_m, 0.0); }

  /// A point `above_m` above the plane of the points (an LED higher than the calibration): the
  /// centre of projection is at (centre_in_floor_m, height_m) whatever the tilt.
  Eigen::Vector2d ProjectAt(const Eigen::Vector2d& point_in_floor_m, double above_m) const {
    // Camera frame: x along floor x, y along floor y (image y down = floor y), z down to the floor.
    const Eigen::Vector3d p(point_in_floor_m.x() - centre_in_floor_m.x(), point_in_floor_m.y() - centre_in_floor_m.y(),
                            height_m - above_m);
    const double c = std::cos(tilt_rad), s = std::sin(tilt_rad);
    const Eigen::Vector3d q(p.x(), c * p.y() - s * p.z(), s * p.y() + c * p.z());
    const double x = q.x() / q.z(), y = q.y() / q.z();
    const double r2 = x * x + y * y;
    const double d = 1.0 + r2 * (k1 + r2 * (k2 + r2 * k3));
    const double xd = x * (d + anamorphic * r2) + 2.0 * p1 * x * y + p2 * (r2 + 2.0 * x * x) + s1 * r2;
    const double yd = y * d + p1 * (r2 + 2.0 * y * y) + 2.0 * p2 * x * y + s3 * r2;
    return {principal_px.x() + focal_px * xd, principal_px.y() + focal_px * yd};
  }
};

}  // namespace navcal::test
