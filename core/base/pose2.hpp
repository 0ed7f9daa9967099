#pragma once

#include <cmath>
#include <numbers>

namespace navcal::core {

/// Wraps an angle to (-pi, pi].
inline double WrapAngle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * std::numbers::pi);
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

/// A planar rigid pose (SE(2)): position in metres, heading in radians.
/// `a_from_b` maps points of frame b into frame a.
struct Pose2 {
  double x_m = 0.0;        ///< metres
  double y_m = 0.0;        ///< metres
  double theta_rad = 0.0;  ///< radians, counter-clockwise from the x axis

  Pose2 operator*(const Pose2& b) const {
    const double c = std::cos(theta_rad), s = std::sin(theta_rad);
    return {x_m + c * b.x_m - s * b.y_m, y_m + s * b.x_m + c * b.y_m, WrapAngle(theta_rad + b.theta_rad)};
  }
  Pose2 Inverse() const {
    const double c = std::cos(theta_rad), s = std::sin(theta_rad);
    return {-c * x_m - s * y_m, s * x_m - c * y_m, WrapAngle(-theta_rad)};
  }
};

}  // namespace navcal::core
