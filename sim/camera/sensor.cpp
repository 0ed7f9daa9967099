#include "sim/camera/sensor.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace navcal::sim {
namespace {

constexpr int kDnMax = 4095;                    // 12-bit raw
constexpr std::size_t kNormalTable = 1u << 20;  // 4 MB of N(0, 1); rows start at random offsets

// Noise sigma in electrons of one row: sqrt(shot * signal + read^2) (Poisson shot noise in its
// Gaussian limit). Written so that it vectorises: restrict pointers, scalars by value, no table
// look-ups (the file is built with -fno-math-errno so that sqrt does too).
void RowSigma(const float* __restrict electrons, float* __restrict sigma, int cols, float shot, float read_variance) {
  for (int u = 0; u < cols; ++u) sigma[u] = std::sqrt(shot * std::max(electrons[u], 0.0f) + read_variance);
}

// One row of electrons plus noise -> 12-bit DN, before the tone curve.
void RowToDn(const float* __restrict electrons, const float* __restrict sigma, const float* __restrict normal,
             int* __restrict dn, int cols, float full_well, float dn_per_e) {
  for (int u = 0; u < cols; ++u) {
    const float noisy = std::min(std::max(electrons[u], 0.0f) + sigma[u] * normal[u], full_well);
    // Rounded, then clamped as an integer: a float clamp to known bounds makes GCC 12 pick an
    // unsigned conversion that SSE2 lacks, and the loop stays scalar.
    dn[u] = std::clamp(static_cast<int>(noisy * dn_per_e + 0.5f), 0, kDnMax);
  }
}

}  // namespace

Sensor::Sensor(const SensorConfig& config, int width, int height, double cx, double cy, std::uint64_t seed)
    : config_(config),
      electrons_per_radiance_(config.exposure_s * config.sensitivity_e_per_s),
      noise_key_(seed ^ StableHash("camera.noise.rows")) {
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
    tone_lut_[dn] = static_cast<unsigned char>(std::lround(std::clamp(y, 0.0, 1.0) * 255.0));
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

void Sensor::ReadOut(const cv::Mat& electrons, cv::Mat& frame, std::uint64_t frame_key) const {
  ReadOut(electrons, cv::Mat(), {}, frame, frame_key);
}

cv::Mat Sensor::NoiseSigma(const cv::Mat& electrons) const {
  CV_Assert(electrons.type() == CV_32FC1);
  cv::Mat sigma(electrons.size(), CV_32FC1);
  const float shot = config_.shot_noise ? 1.0f : 0.0f;
  const float read_variance = static_cast<float>(config_.read_noise_e * config_.read_noise_e);
  for (int v = 0; v < electrons.rows; ++v)
    RowSigma(electrons.ptr<float>(v), sigma.ptr<float>(v), electrons.cols, shot, read_variance);
  return sigma;
}

void Sensor::ReadOut(const cv::Mat& base, const cv::Mat& base_sigma, const std::vector<ElectronPatch>& patches,
                     cv::Mat& frame, std::uint64_t frame_key) const {
  CV_Assert(base.type() == CV_32FC1 && (base_sigma.empty() || base_sigma.size() == base.size()));
  frame.create(base.size(), CV_8UC1);
  const std::uint64_t frame_noise = CounterHash(noise_key_, frame_key);
  const float full_well = static_cast<float>(config_.full_well_e);
  const float dn_per_e = static_cast<float>(config_.gain * kDnMax / config_.full_well_e);
  const float shot = config_.shot_noise ? 1.0f : 0.0f;
  const float read_variance = static_cast<float>(config_.read_noise_e * config_.read_noise_e);
  const int cols = base.cols;
  // One thread: frames are read out in parallel with each other (sim/camera/frame_render_queue).
  std::vector<int> dn(static_cast<std::size_t>(cols));
  std::vector<float> sigma(static_cast<std::size_t>(cols));
  for (int v = 0; v < base.rows; ++v) {
    const float* normal = normal_table_.data() + CounterHash(frame_noise, static_cast<std::uint64_t>(v)) % kNormalTable;
    const float* row_sigma = base_sigma.empty() ? sigma.data() : base_sigma.ptr<float>(v);
    if (base_sigma.empty()) RowSigma(base.ptr<float>(v), sigma.data(), cols, shot, read_variance);
    RowToDn(base.ptr<float>(v), row_sigma, normal, dn.data(), cols, full_well, dn_per_e);
    for (const ElectronPatch& p : patches) {
      if (v < p.rect.y || v >= p.rect.y + p.rect.height) continue;
      const float* e = p.electrons.ptr<float>(v - p.rect.y);
      const int x = p.rect.x, w = p.rect.width;
      RowSigma(e, sigma.data() + x, w, shot, read_variance);
      RowToDn(e, sigma.data() + x, normal + x, dn.data() + x, w, full_well, dn_per_e);
    }
    // Plain pointers: a char store may alias anything, so the vector's pointers would be reloaded
    // after every pixel.
    unsigned char* __restrict out = frame.ptr<unsigned char>(v);
    const unsigned char* __restrict lut = tone_lut_.data();
    const int* __restrict row_dn = dn.data();
    for (int u = 0; u < cols; ++u) out[u] = lut[row_dn[u]];
  }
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
