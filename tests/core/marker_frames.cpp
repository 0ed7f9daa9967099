#include "tests/core/marker_frames.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/core.hpp>

namespace navcal::test {
namespace {

struct Floor {
  double level = 0.0;
  double gx = 0.0;  // grey levels per pixel
  double gy = 0.0;
  double noise = 0.0;
};

struct Glare {
  double x = 0.0, y = 0.0, sx = 0.0, sy = 0.0, angle = 0.0, amplitude = 0.0;
};

struct Disc {
  double x = 0.0, y = 0.0, radius = 0.0, blur = 0.0, contrast = 0.0;
};

// A disc convolved with a Gaussian, sampled 4 x 4 times per pixel: the edge profile across the
// rim is 0.5 erfc((d - r) / (sqrt(2) blur)), which is the exact blurred edge for r >> blur and
// within a few per cent of it for the 3 px discs. Symmetric about the centre, so the centre is
// the truth for any unbiased centroid.
void AddDisc(cv::Mat& acc, const Disc& d) {
  const double reach = d.radius + 4.0 * d.blur + 1.0;
  const int x0 = std::max(0, static_cast<int>(std::floor(d.x - reach)));
  const int x1 = std::min(acc.cols - 1, static_cast<int>(std::ceil(d.x + reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(d.y - reach)));
  const int y1 = std::min(acc.rows - 1, static_cast<int>(std::ceil(d.y + reach)));
  constexpr int kSub = 4;
  for (int y = y0; y <= y1; ++y) {
    auto* row = acc.ptr<double>(y);
    for (int x = x0; x <= x1; ++x) {
      double sum = 0.0;
      for (int j = 0; j < kSub; ++j) {
        for (int i = 0; i < kSub; ++i) {
          const double u = x - 0.5 + (i + 0.5) / kSub - d.x;
          const double v = y - 0.5 + (j + 0.5) / kSub - d.y;
          sum += 0.5 * std::erfc((std::hypot(u, v) - d.radius) / (std::sqrt(2.0) * d.blur));
        }
      }
      row[x] += d.contrast * sum / (kSub * kSub);
    }
  }
}

void AddGlare(cv::Mat& acc, const Glare& g) {
  const double reach = 4.0 * std::max(g.sx, g.sy);
  const int x0 = std::max(0, static_cast<int>(g.x - reach));
  const int x1 = std::min(acc.cols - 1, static_cast<int>(g.x + reach));
  const int y0 = std::max(0, static_cast<int>(g.y - reach));
  const int y1 = std::min(acc.rows - 1, static_cast<int>(g.y + reach));
  const double c = std::cos(g.angle), s = std::sin(g.angle);
  for (int y = y0; y <= y1; ++y) {
    auto* row = acc.ptr<double>(y);
    for (int x = x0; x <= x1; ++x) {
      const double u = (c * (x - g.x) + s * (y - g.y)) / g.sx;
      const double v = (-s * (x - g.x) + c * (y - g.y)) / g.sy;
      row[x] += g.amplitude * std::exp(-0.5 * (u * u + v * v));
    }
  }
}

// Sensor noise (Gaussian, sigma grey levels, from OpenCV's generator seeded by ours), then 8 bits
// with rounding and clipping, as a camera delivers them.
cv::Mat Quantise(cv::Mat& acc, cv::Mat& noise, double sigma, std::uint64_t seed) {
  noise.create(acc.size(), CV_64FC1);
  cv::RNG(seed).fill(noise, cv::RNG::NORMAL, 0.0, sigma);
  acc += noise;
  cv::Mat grey;
  acc.convertTo(grey, CV_8UC1);  // rounds to nearest and saturates to 0..255
  return grey;
}

}  // namespace

double MarkerFrames::Uniform(double lo, double hi) {
  return lo + (hi - lo) * static_cast<double>(rng_() >> 11) * 0x1.0p-53;
}

MarkerFrame MarkerFrames::Next() {
  const bool with_led = Uniform(0.0, 1.0) >= config_.no_led_fraction;
  const double margin = config_.led_radius_max_px + 4.0;
  std::optional<cv::Point2d> at;
  if (with_led) {
    at = cv::Point2d(Uniform(margin, config_.width_px - margin), Uniform(margin, config_.height_px - margin));
  }
  return At(at);
}

MarkerFrame MarkerFrames::At(std::optional<cv::Point2d> led_px) {
  const auto& c = config_;
  Floor floor;
  floor.level = Uniform(c.background_min, c.background_max);
  const double gradient = Uniform(0.0, c.gradient_max);
  const double direction = Uniform(0.0, 2.0 * M_PI);
  floor.gx = gradient * std::cos(direction) / c.width_px;
  floor.gy = gradient * std::sin(direction) / c.height_px;
  floor.noise = Uniform(c.noise_min, c.noise_max);

  Disc disc;
  disc.radius = Uniform(c.led_radius_min_px, c.led_radius_max_px);
  disc.blur = Uniform(c.led_blur_min_px, c.led_blur_max_px);
  disc.contrast = Uniform(c.led_contrast_min, c.led_contrast_max);
  // What the camera shows of the LED: clipped at 255. Glare is at most a fraction of it, also in
  // frames without the LED (the same LED would have that contrast there).
  const double visible_contrast = std::min(disc.contrast, 255.0 - floor.level - floor.gx * c.width_px);

  cv::Mat& acc = acc_;  // reused: a fresh 2.4 MB buffer per frame costs more in page faults than drawing it
  acc.create(c.height_px, c.width_px, CV_64FC1);
  for (int y = 0; y < c.height_px; ++y) {
    auto* row = acc.ptr<double>(y);
    for (int x = 0; x < c.width_px; ++x) row[x] = floor.level + floor.gx * x + floor.gy * y;
  }
  const int glares = static_cast<int>(Uniform(0.0, c.glare_max + 1.0));
  for (int i = 0; i < glares; ++i) {
    Glare g;
    g.sx = Uniform(c.glare_sigma_min_px, c.glare_sigma_max_px);
    g.sy = Uniform(c.glare_sigma_min_px, c.glare_sigma_max_px);
    g.angle = Uniform(0.0, M_PI);
    g.amplitude = Uniform(0.1, c.glare_max_relative) * std::abs(visible_contrast);
    // Anywhere, but not under the LED: at 2.5 sigma a patch adds under 5 % of its peak there, a
    // nearly flat pedestal that the local background absorbs (a slope under the LED would bias
    // any centroid, which is not what these frames test).
    for (int attempt = 0; attempt < 100; ++attempt) {
      g.x = Uniform(0.0, c.width_px);
      g.y = Uniform(0.0, c.height_px);
      if (!led_px || std::hypot(g.x - led_px->x, g.y - led_px->y) > 2.5 * std::max(g.sx, g.sy) + disc.radius) break;
    }
    if (led_px && std::hypot(g.x - led_px->x, g.y - led_px->y) <= 2.5 * std::max(g.sx, g.sy) + disc.radius) continue;
    AddGlare(acc, g);
  }
  if (led_px) {
    disc.x = led_px->x;
    disc.y = led_px->y;
    AddDisc(acc, disc);
  }
  MarkerFrame frame;
  frame.led_px = led_px;
  frame.led_radius_px = led_px ? disc.radius : 0.0;
  frame.grey = Quantise(acc, noise_, floor.noise, rng_());
  const int specks = static_cast<int>(Uniform(0.0, c.speck_max + 1.0));
  std::vector<cv::Rect> placed;
  for (int i = 0; i < specks; ++i) {
    const int side = 1 + static_cast<int>(Uniform(0.0, c.speck_max_px));
    const int x = static_cast<int>(Uniform(0.0, c.width_px - side));
    const int y = static_cast<int>(Uniform(0.0, c.height_px - side));
    // Each speck on its own: two touching ones would be one blob of 5 px or more, which is a
    // marker by the paper's size rule.
    const cv::Rect grown(x - 2, y - 2, side + 4, side + 4);
    if (std::any_of(placed.begin(), placed.end(), [&](const cv::Rect& r) { return (r & grown).area() > 0; })) continue;
    placed.push_back(cv::Rect(x, y, side, side));
    // Clear of the LED: a speck touching it moves a centre by a fair part of a pixel (a known
    // limit, docs/detection.md), which is not what these frames test.
    if (led_px && std::hypot(x + side / 2.0 - led_px->x, y + side / 2.0 - led_px->y) < disc.radius + side + 6.0) {
      continue;
    }
    frame.grey(cv::Rect(x, y, side, side)).setTo(Uniform(150.0, 256.0));
  }
  return frame;
}

MarkerFrame MarkerFrames::With(const std::vector<cv::Point2d>& leds_px) {
  const auto& c = config_;
  acc_.create(c.height_px, c.width_px, CV_64FC1);
  acc_.setTo(30.0);
  for (const auto& p : leds_px) AddDisc(acc_, {p.x, p.y, 4.5, 0.7, 300.0});
  MarkerFrame frame;
  frame.grey = Quantise(acc_, noise_, 2.0, rng_());
  return frame;
}

}  // namespace navcal::test
