#pragma once

#include <cstdint>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "sim/base/random.hpp"
#include "sim/camera/camera_config.hpp"

namespace navcal::sim {

/// One region of a frame whose electrons differ from the static image's: a robot and the reach
/// of the optics around it.
struct ElectronPatch {
  cv::Rect rect;      ///< where, in the frame
  cv::Mat electrons;  ///< CV_32FC1 of rect.size()
};

/// The image sensor and its electronics, from scene radiance to the finished 8-bit frame:
/// electrons = radiance * exposure * sensitivity * vignetting (after the optics' defocus blur),
/// charge above the full well blooms into neighbours, then shot and read noise, clipping, gain,
/// 12-bit quantisation, the tone curve (gamma, contrast, brightness) and optional JPEG.
class Sensor {
 public:
  /// `seed` is the scenario seed; the noise uses the streams "camera.noise.*".
  Sensor(const SensorConfig& config, int width_px, int height_px, double cx_px, double cy_px, std::uint64_t seed);

  /// Electrons collected per unit scene radiance in one exposure (exposure * sensitivity).
  double electrons_per_radiance() const { return electrons_per_radiance_; }
  /// Relative illumination of each pixel (1 at the principal point), CV_32FC1.
  const cv::Mat& vignetting() const { return vignetting_; }
  /// Pixels the optics blur spreads a point over, each side (for patch margins).
  int BlurMarginPx() const;

  /// Scene radiance (CV_32FC1) of the frame region at `origin` -> electrons, in place: defocus
  /// blur, vignetting, exposure. The outer BlurMarginPx() pixels of `patch` are only valid if
  /// the caller extended the patch by that much.
  void Expose(cv::Mat& patch, cv::Point origin) const;
  /// Blooming, in place on electrons: a share of the charge above the full well spills into
  /// the neighbours (Gaussian), conserving charge.
  void Bloom(cv::Mat& electrons) const;
  /// Electrons (CV_32FC1, whole frame) -> the finished CV_8UC1 frame. The noise is fixed by the
  /// seed and `frame_key` (the frame's index) alone, so frames can be read out on any thread, in
  /// any order, with the same result.
  void ReadOut(const cv::Mat& electrons, cv::Mat& frame, std::uint64_t frame_key) const;
  /// The same for the frame that is `base` (whole frame) under `patches` (disjoint), where
  /// `base_sigma` is NoiseSigma(base): the noise of the static pixels is scaled, not recomputed,
  /// and the result is the same bit for bit as ReadOut of the composed electrons.
  void ReadOut(const cv::Mat& base, const cv::Mat& base_sigma, const std::vector<ElectronPatch>& patches,
               cv::Mat& frame, std::uint64_t frame_key) const;
  /// The read-out noise sigma of each pixel of `electrons`, electrons (CV_32FC1): shot and read noise.
  cv::Mat NoiseSigma(const cv::Mat& electrons) const;

  const SensorConfig& config() const { return config_; }

 private:
  SensorConfig config_;
  double electrons_per_radiance_;
  cv::Mat vignetting_;
  std::vector<unsigned char> tone_lut_;  ///< 12-bit DN -> 8-bit grey
  std::vector<float> normal_table_;      ///< N(0, 1) samples; each row reads from a random offset
  std::uint64_t noise_key_;              ///< the stream "camera.noise.rows": offsets by (frame, row)
};

/// When frames happen: nominal period 1 / fps with Gaussian jitter, and dropped frames that
/// never reach the host.
class FrameClock {
 public:
  FrameClock(const SensorConfig& config, std::uint64_t seed, double t0_s = 0.0);

  struct Tick {
    std::int64_t index = 0;   ///< 0-based index of the delivered frame
    double t_s = 0.0;         ///< start of its exposure, seconds
    double exposure_s = 0.0;  ///< exposure time, seconds
  };
  /// The next delivered frame (dropped ones are skipped and counted).
  Tick Next();
  std::int64_t dropped() const { return dropped_; }

 private:
  SensorConfig config_;
  double t0_s_;
  std::int64_t slot_ = 0;
  std::int64_t delivered_ = 0;
  std::int64_t dropped_ = 0;
  double last_t_s_ = -1e300;
  RandomStream jitter_rng_;
  RandomStream drop_rng_;
};

}  // namespace navcal::sim
