#include "sim/sensor.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core/utility.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace navcal::sim {
namespace {

constexpr int kDnMax = 4095;                    // 12-bit raw
constexpr std::size_t kNormalTable = 1u << 20;  // 4 MB of N(0, 1); rows start at random offsets
constexpr int kSigmaBins = 4096;

}  // namespace

Sensor::Sensor(const SensorConfig& config, int width, int height, double cx, double cy, std::uint64_t seed)
    : config_(config),
      electrons_per_radiance_(config.exposure_s * config.sensitivity_e_per_s),
      row_rng_(seed, "camera.noise.rows") {
  // Vignetting: 1 - v (r / r_corner)^2, a natural cos^4-like falloff to 1 - v in the corners.
  vignetting_.create(height, width, CV_32FC1);
  const double r2_corner = std::max({cx * cx + cy * cy, (width - 1 - cx) * (width - 1 - cx) + cy * cy,
                                     cx * cx + (height - 1 - cy) * (height - 1 - cy),
                                     (width - 1 - cx) * (width - 1 - cx) + (height - 1 - cy) * (height - 1 - cy)});
  for (int v = 0; v < height; ++v) {
    float* row = vignetting_.ptr<float>(v);
    for (int u = 0; u < width; ++u) {
      const double r2 = ((u - cx) * (u - cx) + (v - cy) * (v - cy)) / r2_corner;
      row[u] = static_cast<float>(1.0 - config.vignetting * r2);
    }
  }
  // Tone curve on the 12-bit value: y = (x^(1/gamma) - 0.5) * contrast + 0.5 + brightness.
  tone_lut_.resize(kDnMax + 1);
  for (int dn = 0; dn <= kDnMax; ++dn) {
    const double x = dn / static_cast<double>(kDnMax);
    const double y = (std::pow(x, 1.0 / config.gamma) - 0.5) * config.contrast + 0.5 + config.brightness;
    tone_lut_[dn] = static_cast<float>(std::clamp(y, 0.0, 1.0) * 255.0);
  }
  // Noise sigma in electrons: sqrt(shot + read^2), binned over 0..2 full wells.
  sigma_bin_e_ = static_cast<float>(2.0 * config.full_well_e / kSigmaBins);
  sigma_lut_.resize(kSigmaBins);
  for (int i = 0; i < kSigmaBins; ++i) {
    const double e = (i + 0.5) * sigma_bin_e_;
    sigma_lut_[i] =
        static_cast<float>(std::sqrt((config.shot_noise ? e : 0.0) + config.read_noise_e * config.read_noise_e));
  }
  RandomStream table_rng(seed, "camera.noise.table");
  normal_table_.resize(kNormalTable + static_cast<std::size_t>(width));
  for (float& n : normal_table_) n = static_cast<float>(table_rng.Normal());
}

int Sensor::BlurMarginPx() const {
  return static_cast<int>(std::ceil(3.0 * config_.defocus_sigma_px + 3.0 * config_.bloom_sigma_px)) + 1;
}

void Sensor::Expose(cv::Mat& patch, cv::Point origin) const {
  if (config_.defocus_sigma_px > 0.0) {
    cv::GaussianBlur(patch, patch, cv::Size(0, 0), config_.defocus_sigma_px, config_.defocus_sigma_px,
                     cv::BORDER_REPLICATE);
  }
  const cv::Rect r(origin, patch.size());
  cv::multiply(patch, vignetting_(r), patch, electrons_per_radiance_);
}

void Sensor::Bloom(cv::Mat& patch) const {
  // Blooming: a share of the charge above the full well spills into the neighbours (Gaussian),
  // conserving charge. Symmetric, so it widens the saturated LED without moving its centre.
  if (config_.bloom_fraction > 0.0) {
    cv::Mat excess;
    cv::subtract(patch, cv::Scalar(config_.full_well_e), excess);
    cv::max(excess, 0.0, excess);
    double max_excess = 0.0;
    cv::minMaxLoc(excess, nullptr, &max_excess);
    if (max_excess > 0.0) {
      excess *= config_.bloom_fraction;
      cv::Mat spill;
      cv::GaussianBlur(excess, spill, cv::Size(0, 0), config_.bloom_sigma_px, config_.bloom_sigma_px,
                       cv::BORDER_CONSTANT);
      patch -= excess;
      patch += spill;
    }
  }
}

void Sensor::ReadOut(const cv::Mat& electrons, cv::Mat& frame) {
  CV_Assert(electrons.type() == CV_32FC1);
  frame.create(electrons.size(), CV_8UC1);
  std::vector<std::size_t> offsets(static_cast<std::size_t>(electrons.rows));
  for (auto& o : offsets) o = static_cast<std::size_t>(row_rng_.NextU64() % kNormalTable);
  const float full_well = static_cast<float>(config_.full_well_e);
  const float dn_per_e = static_cast<float>(config_.gain * kDnMax / config_.full_well_e);
  const float inv_bin = 1.0f / sigma_bin_e_;
  cv::parallel_for_(cv::Range(0, electrons.rows), [&](const cv::Range& rows) {
    for (int v = rows.start; v < rows.end; ++v) {
      const float* e = electrons.ptr<float>(v);
      const float* n = normal_table_.data() + offsets[v];
      unsigned char* out = frame.ptr<unsigned char>(v);
      for (int u = 0; u < electrons.cols; ++u) {
        const float ev = std::max(e[u], 0.0f);
        const int bin = std::min(static_cast<int>(ev * inv_bin), kSigmaBins - 1);
        const float noisy = std::min(ev + sigma_lut_[bin] * n[u], full_well);
        const float dn = std::clamp(noisy * dn_per_e, 0.0f, static_cast<float>(kDnMax));
        out[u] = static_cast<unsigned char>(tone_lut_[static_cast<int>(dn + 0.5f)] + 0.5f);
      }
    }
  });
  if (config_.jpeg_quality > 0) {
    std::vector<unsigned char> bytes;
    cv::imencode(".jpg", frame, bytes, {cv::IMWRITE_JPEG_QUALITY, config_.jpeg_quality});
    frame = cv::imdecode(bytes, cv::IMREAD_GRAYSCALE);
  }
}

FrameClock::FrameClock(const SensorConfig& config, std::uint64_t seed, double t0_s)
    : config_(config), t0_s_(t0_s), jitter_rng_(seed, "camera.jitter"), drop_rng_(seed, "camera.drop") {}

FrameClock::Tick FrameClock::Next() {
  const double period = 1.0 / config_.fps;
  for (;;) {
    const double nominal = t0_s_ + static_cast<double>(slot_++) * period;
    // Jitter never reorders frames: a frame starts at least one exposure after the previous one.
    double t = nominal + (config_.jitter_s > 0.0 ? jitter_rng_.Normal(0.0, config_.jitter_s) : 0.0);
    t = std::max({t, t0_s_, last_t_s_ + config_.exposure_s});
    if (config_.drop_probability > 0.0 && drop_rng_.Bernoulli(config_.drop_probability)) {
      ++dropped_;
      continue;
    }
    last_t_s_ = t;
    return {delivered_++, t, config_.exposure_s};
  }
}

}  // namespace navcal::sim
