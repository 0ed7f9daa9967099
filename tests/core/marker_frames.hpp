#pragma once

#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace navcal::test {

/// Independent overhead-camera frames for the detector and tracker tests, made without the
/// project's own synthetic scenes (tools/synthetic): a floor with uneven light and sensor noise, an
/// LED disc blurred by the optics, dim glare patches and bright specks, each drawn at random.
struct MarkerFramesConfig {
  int width_px = 640;
  int height_px = 480;
  double led_radius_min_px = 3.0;  ///< emitting disc radius, drawn uniformly in [min, max]
  double led_radius_max_px = 6.0;
  double led_blur_min_px = 0.5;  ///< optics: Gaussian blur sigma of the disc's edge, [min, max]
  double led_blur_max_px = 1.0;
  double led_contrast_min = 180.0;  ///< LED level above the floor before clipping at 255, [min, max]
  double led_contrast_max = 400.0;
  double background_min = 15.0;  ///< floor grey level, [min, max]
  double background_max = 50.0;
  double gradient_max = 20.0;  ///< floor levels added across the frame (a random direction), at most
  double noise_min = 1.5;      ///< sensor noise sigma, grey levels, [min, max]
  double noise_max = 3.0;
  int glare_max = 4;                ///< glare patches per frame, 0..max
  double glare_sigma_min_px = 8.0;  ///< Gaussian patch sigma on each axis, [min, max]: 40..120 px across
  double glare_sigma_max_px = 25.0;
  double glare_max_relative = 0.6;  ///< glare peak above the floor, at most this fraction of the LED's contrast
  int speck_max = 20;               ///< specks (dust, hot pixels) per frame, 0..max
  int speck_max_px = 4;             ///< speck side 1..max, below the 5 px size rule
  double no_led_fraction = 0.15;    ///< frames without an LED
};

/// One frame and where its LED is.
struct MarkerFrame {
  cv::Mat grey;                       ///< CV_8UC1
  std::optional<cv::Point2d> led_px;  ///< LED centre (OpenCV convention), or none in this frame
  double led_radius_px = 0.0;
};

/// Draws frames; the same seed gives the same frames (std::mt19937_64 is specified exactly, the
/// uniform draws are written here, the noise comes from cv::RNG seeded from it).
class MarkerFrames {
 public:
  explicit MarkerFrames(MarkerFramesConfig config = {}, std::uint64_t seed = 1) : config_(config), rng_(seed) {}

  /// A frame with the LED at a random position (or none, at the configured fraction).
  MarkerFrame Next();
  /// A frame with the LED at `led_px` (none: no LED); floor, glare and specks drawn at random but
  /// kept clear of the LED so that they do not lean on its centre.
  MarkerFrame At(std::optional<cv::Point2d> led_px);
  /// A frame with several LEDs at the given centres (radius 4.5 px, saturated), floor and noise only.
  MarkerFrame With(const std::vector<cv::Point2d>& leds_px);

  double Uniform(double lo, double hi);  ///< [lo, hi)

 private:
  MarkerFramesConfig config_;
  std::mt19937_64 rng_;
  cv::Mat acc_, noise_;  // scratch, reused from frame to frame
};

}  // namespace navcal::test
