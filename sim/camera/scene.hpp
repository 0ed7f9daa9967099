#pragma once

#include <cstdint>

#include <opencv2/core/mat.hpp>
#include <opencv2/core/matx.hpp>

#include "core/base/pose2.hpp"
#include "sim/camera/camera_config.hpp"

namespace navcal::sim {

/// Radiance unit: a white (albedo 1) Lambertian surface under the ambient light alone has
/// radiance 1. Lamps add diffuse light and specular glare on glossy surfaces.

/// Diffuse irradiance (ambient units) on a surface at `point_m` with unit normal `normal`:
/// ambient + each lamp's power * cos(incidence) / distance^2 (power is the irradiance 1 m straight
/// below it) + the sunlit window patch on horizontal surfaces.
double Irradiance(const SceneConfig& scene, const cv::Vec3d& point_m, const cv::Vec3d& normal);

/// Specular glare radiance at a glossy surface point seen from `eye_m`: a Gaussian lobe of
/// angular width `spread_rad` around each lamp's mirror direction, of peak `peak_scale * lamp.glare`
/// (1 for the floor), so a lamp's glare scales every glossy surface alike.
double LampGlare(const SceneConfig& scene, const cv::Vec3d& point_m, const cv::Vec3d& normal, const cv::Vec3d& eye_m,
                 double peak_scale, double spread_rad);

/// The floor's diffuse radiance (albedo times irradiance) as a texture: tiles with a little
/// albedo spread, dark seams, stains, fine grain, the field boundary tape, the window patch.
/// Texel (i, j) is centred at (x0 + (j + 0.5) texel, y0 + (i + 0.5) texel). Seeded.
cv::Mat MakeFloorTexture(const SceneConfig& scene, double x0_m, double y0_m, int cols, int rows, double texel_m,
                         std::uint64_t seed);

/// Where a robot's box and LED are at one instant (derived from its pose).
struct RobotPlacement {
  double box_x_m = 0.0;  ///< box centre, floor frame
  double box_y_m = 0.0;
  double cos_theta = 1.0;  ///< heading
  double sin_theta = 0.0;
  cv::Vec3d led_m;                           ///< (main) LED centre, floor frame
  bool has_second_led = false;               ///< a two-LED marker
  cv::Vec3d second_led_m;                    ///< the second LED's centre, floor frame (if has_second_led)
  double eye_in_box_m[3] = {0.0, 0.0, 0.0};  ///< the camera centre in the box frame (x forward, y left, z up)
};

/// A robot's body and LEDs as seen along rays from the camera centre: ray casting against the
/// box (top and sides) with diffuse and glossy shading, and each LED disc with its beam falloff.
class RobotAppearance {
 public:
  /// The robot `look` in the room `scene` (its lamps, albedos, LED radiance and beam).
  RobotAppearance(const SceneConfig& scene, const RobotLook& look, const cv::Vec3d& eye_m);
  /// The robot of the scene's scalar body_* and led_* fields.
  RobotAppearance(const SceneConfig& scene, const cv::Vec3d& eye_m);

  /// Places the robot at a pose (axle midpoint and heading in the floor frame).
  RobotPlacement Place(const core::Pose2& pose_in_floor) const;
  /// If the ray eye + s * dir (s > 0) hits the box, returns true and its radiance.
  bool ShadeBody(const cv::Vec3d& dir, const RobotPlacement& at, float& radiance) const;
  /// The LED's radiance seen from the camera minus that of the top it covers: the beam falls as
  /// cos^m of the angle off the LED axis (m = 1 for 120 degrees: Lambertian), so the radiance
  /// goes as cos^(m-1); the disc's projected area supplies the rest of the falloff.
  double LedExtraRadiance(const RobotPlacement& at) const { return LedExtraRadiance(at.led_m); }
  /// The same for an LED centred at `led_m` on the top (the second LED of a pair).
  double LedExtraRadiance(const cv::Vec3d& led_m) const;
  /// How the rays of one pixel meet the box over an exposure, decided from the pixel-centre ray
  /// `dir` and the box at `at`: kTop when every ray within `margin_m` of it (on the top and floor
  /// planes) hits the top face of every box within `margin_m` of `at` (then `radiance` is the top's
  /// radiance where `dir` lands), kMiss when none hits the box, kEdge otherwise.
  enum class RayCover { kTop, kMiss, kEdge };
  RayCover Classify(const cv::Vec3d& dir, const RobotPlacement& at, double margin_m, float& radiance) const;
  /// The eight corners of the box (for the region it covers in the image).
  void Corners(const RobotPlacement& at, cv::Vec3d corners[8]) const;
  double led_radius_m() const { return led_radius_m_; }
  double second_led_radius_m() const { return second_led_radius_m_; }
  const RobotLook& look() const { return look_; }

 private:
  /// Radiance of the top face at floor (x, y): diffuse plus the lamps' glossy reflection, which
  /// depends only on where on the top plane the ray lands (tabulated at construction).
  double TopRadiance(double x_m, double y_m) const;

  SceneConfig scene_;
  RobotLook look_;
  cv::Vec3d eye_m_;
  cv::Mat top_radiance_;  ///< CV_32FC1 table over the field and a margin
  double top_x0_m_ = 0.0, top_y0_m_ = 0.0;
  double half_length_m_, half_width_m_, height_m_;
  double led_radius_m_;
  double second_led_radius_m_;
  double beam_exponent_;  ///< intensity ~ cos^m(angle); m = ln 0.5 / ln cos(half beam)
};

}  // namespace navcal::sim
