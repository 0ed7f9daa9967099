#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace navcal::testing {

/// Radial profile of a synthetic LED.
enum class LedProfile {
  kGaussian,  ///< exp(-2 r^2 / radius^2): radius_px is the 1/e^2 radius (2 sigma), integrated over each pixel
  kDisc,      ///< flat disc of radius radius_px, anti-aliased by pixel coverage (16x16 sub-samples)
};

/// One LED at a known sub-pixel centre (OpenCV convention: the centre of pixel (0,0) is (0,0)).
struct SyntheticLed {
  double x_px = 0.0;         ///< centre x, pixels
  double y_px = 0.0;         ///< centre y, pixels
  double radius_px = 4.0;    ///< see LedProfile; the issue's range is 3..6
  double amplitude = 230.0;  ///< grey levels above the background at the centre (before gain and clipping)
  LedProfile profile = LedProfile::kGaussian;
};

/// A broad dim reflection (Gaussian blob, possibly elongated).
struct SyntheticGlare {
  double x_px = 0.0;
  double y_px = 0.0;
  double sigma_x_px = 8.0;
  double sigma_y_px = 5.0;
  double amplitude = 40.0;  ///< grey levels above the background
};

/// A synthetic overhead-camera frame: a floor, LEDs, glare, small bright specks, sensor noise.
struct SyntheticScene {
  int width = 640;
  int height = 480;
  double background = 20.0;  ///< floor grey level
  double gradient = 0.0;     ///< grey levels added across the frame, left to right (uneven lighting)
  double gain = 1.0;         ///< exposure multiplier applied to the floor, LEDs and glare before noise
  double noise_sigma = 2.0;  ///< additive Gaussian sensor noise, grey levels
  std::vector<SyntheticLed> leds;
  std::vector<SyntheticGlare> glares;
  int specks = 0;              ///< bright specks (dust, hot pixels), each 1x1 .. speck_max_px square
  int speck_max_px = 2;        ///< the largest speck side, pixels (below the 5 px size rule)
  double speck_level = 255.0;  ///< grey level of a speck
  std::uint64_t seed = 1;      ///< noise and speck positions; the same seed gives the same frame
};

/// Renders the scene as an 8-bit grey image (values rounded and clipped to 0..255).
cv::Mat RenderScene(const SyntheticScene& scene);

/// A small deterministic random source (splitmix64 + Box-Muller), the same on every platform.
class SyntheticRandom {
 public:
  explicit SyntheticRandom(std::uint64_t seed) : state_(seed) {}
  std::uint64_t NextU64();
  double Uniform();  ///< [0, 1)
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }
  double Normal();  ///< N(0, 1)

 private:
  std::uint64_t state_;
};

}  // namespace navcal::testing
