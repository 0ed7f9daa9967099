#include "sim/camera/lens.hpp"

#include <cmath>

namespace navcal::sim {

// The tilt matrix of a sensor rotated by tau_x, tau_y (OpenCV computeTiltProjectionMatrix):
// R = Ry(tau_y) Rx(tau_x), then a projection back onto the plane z = 1 that keeps the optical
// axis fixed: Pz = [[R22, 0, -R02], [0, R22, -R12], [0, 0, 1]]; matTilt = Pz R.
Lens::Lens(const LensConfig& config) : config_(config) {
  const double cx = std::cos(config.tau_x_rad), sx = std::sin(config.tau_x_rad);
  const double cy = std::cos(config.tau_y_rad), sy = std::sin(config.tau_y_rad);
  const double rx[3][3] = {{1, 0, 0}, {0, cx, sx}, {0, -sx, cx}};
  const double ry[3][3] = {{cy, 0, -sy}, {0, 1, 0}, {sy, 0, cy}};
  double r[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      r[i][j] = 0.0;
      for (int k = 0; k < 3; ++k) r[i][j] += ry[i][k] * rx[k][j];
    }
  const double pz[3][3] = {{r[2][2], 0, -r[0][2]}, {0, r[2][2], -r[1][2]}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      tilt_[i][j] = 0.0;
      for (int k = 0; k < 3; ++k) tilt_[i][j] += pz[i][k] * r[k][j];
    }
}

// x'' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2) + s1 r^2 + s2 r^4
// y'' = y (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y^2) + 2 p2 x y + s3 r^2 + s4 r^4
// then (x''', y''') = the tilt matrix applied to (x'', y'', 1), divided by its third component.
cv::Point2d Lens::DistortNormalized(const cv::Point2d& xy) const {
  const LensConfig& c = config_;
  const double x = xy.x, y = xy.y;
  const double r2 = x * x + y * y, r4 = r2 * r2, r6 = r4 * r2;
  const double radial = 1.0 + c.k1 * r2 + c.k2 * r4 + c.k3 * r6;
  const double xd = x * radial + 2.0 * c.p1 * x * y + c.p2 * (r2 + 2.0 * x * x) + c.s1 * r2 + c.s2 * r4;
  const double yd = y * radial + c.p1 * (r2 + 2.0 * y * y) + 2.0 * c.p2 * x * y + c.s3 * r2 + c.s4 * r4;
  const double tx = tilt_[0][0] * xd + tilt_[0][1] * yd + tilt_[0][2];
  const double ty = tilt_[1][0] * xd + tilt_[1][1] * yd + tilt_[1][2];
  const double tz = tilt_[2][0] * xd + tilt_[2][1] * yd + tilt_[2][2];
  const double inv = tz != 0.0 ? 1.0 / tz : 1.0;
  return {tx * inv, ty * inv};
}

cv::Point2d Lens::IdealPixel(const cv::Point2d& xy) const {
  return {config_.fx_px * xy.x + config_.skew_px * xy.y + config_.cx_px, config_.fy_px * xy.y + config_.cy_px};
}

cv::Point2d Lens::IdealNormalized(const cv::Point2d& ideal_px) const {
  const double y = (ideal_px.y - config_.cy_px) / config_.fy_px;
  return {(ideal_px.x - config_.cx_px - config_.skew_px * y) / config_.fx_px, y};
}

cv::Point2d Lens::PixelFromNormalized(const cv::Point2d& xy) const { return IdealPixel(DistortNormalized(xy)); }

// Newton's method on F(x) = Distort(x) - target in the normalised plane, with a central
// difference Jacobian. Starting from the target itself it converges in 3-6 steps for any
// realistic lens; a step is halved while it does not reduce the residual.
std::optional<cv::Point2d> Lens::NormalizedFromPixel(const cv::Point2d& pixel, std::optional<cv::Point2d> guess) const {
  const cv::Point2d target = IdealNormalized(pixel);
  cv::Point2d x = guess.value_or(target);
  cv::Point2d f = DistortNormalized(x) - target;
  double err = std::sqrt(f.x * f.x + f.y * f.y);
  constexpr double kH = 1e-7;
  for (int iter = 0; iter < 50 && err > 1e-15; ++iter) {
    const cv::Point2d dx = (DistortNormalized({x.x + kH, x.y}) - DistortNormalized({x.x - kH, x.y})) / (2 * kH);
    const cv::Point2d dy = (DistortNormalized({x.x, x.y + kH}) - DistortNormalized({x.x, x.y - kH})) / (2 * kH);
    const double det = dx.x * dy.y - dy.x * dx.y;
    if (!std::isfinite(det) || std::abs(det) < 1e-12) return std::nullopt;
    cv::Point2d step{(dy.y * f.x - dy.x * f.y) / det, (-dx.y * f.x + dx.x * f.y) / det};
    double scale = 1.0;
    for (int halving = 0; halving < 30; ++halving) {
      const cv::Point2d xn = x - step * scale;
      const cv::Point2d fn = DistortNormalized(xn) - target;
      const double en = std::sqrt(fn.x * fn.x + fn.y * fn.y);
      if (en < err) {
        x = xn;
        f = fn;
        err = en;
        break;
      }
      scale *= 0.5;
      if (halving == 29) return err < 1e-10 ? std::optional<cv::Point2d>(x) : std::nullopt;
    }
  }
  if (!(err < 1e-10)) return std::nullopt;
  return x;
}

cv::Point2d Lens::Distort(const cv::Point2d& ideal_px) const { return PixelFromNormalized(IdealNormalized(ideal_px)); }

std::optional<cv::Point2d> Lens::Undistort(const cv::Point2d& distorted_px) const {
  const auto xy = NormalizedFromPixel(distorted_px);
  if (!xy) return std::nullopt;
  return IdealPixel(*xy);
}

}  // namespace navcal::sim
