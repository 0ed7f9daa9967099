#include "tools/synthetic/synthetic_led.hpp"

#include <algorithm>
#include <cmath>

namespace navcal::testing {

std::uint64_t SyntheticRandom::NextU64() {
  std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

double SyntheticRandom::Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

double SyntheticRandom::Normal() {
  const double u1 = 1.0 - Uniform();  // (0, 1]
  const double u2 = Uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

namespace {

// Mean over pixel [c - 0.5, c + 0.5] of exp(-(u - mu)^2 / (2 s^2)), exactly, via erf.
double PixelGauss1D(double c, double mu, double s) {
  const double k = 1.0 / (std::sqrt(2.0) * s);
  return 0.5 * std::sqrt(2.0 * M_PI) * s * (std::erf((c + 0.5 - mu) * k) - std::erf((c - 0.5 - mu) * k));
}

void AddLed(cv::Mat& image, const SyntheticLed& led, double gain) {
  const double reach = led.profile == LedProfile::kGaussian ? 2.0 * led.radius_px + 2.0 : led.radius_px + 2.0;
  const int x0 = std::max(0, static_cast<int>(std::floor(led.x_px - reach)));
  const int x1 = std::min(image.cols - 1, static_cast<int>(std::ceil(led.x_px + reach)));
  const int y0 = std::max(0, static_cast<int>(std::floor(led.y_px - reach)));
  const int y1 = std::min(image.rows - 1, static_cast<int>(std::ceil(led.y_px + reach)));
  const double a = led.amplitude * gain;
  for (int y = y0; y <= y1; ++y) {
    double* row = image.ptr<double>(y);
    for (int x = x0; x <= x1; ++x) {
      if (led.profile == LedProfile::kGaussian) {
        const double s = 0.5 * led.radius_px;
        row[x] += a * PixelGauss1D(x, led.x_px, s) * PixelGauss1D(y, led.y_px, s);
      } else {
        constexpr int kSub = 16;
        int inside = 0;
        for (int j = 0; j < kSub; ++j) {
          const double dy = y - 0.5 + (j + 0.5) / kSub - led.y_px;
          for (int i = 0; i < kSub; ++i) {
            const double dx = x - 0.5 + (i + 0.5) / kSub - led.x_px;
            if (dx * dx + dy * dy <= led.radius_px * led.radius_px) ++inside;
          }
        }
        row[x] += a * inside / (kSub * kSub);
      }
    }
  }
}

}  // namespace

cv::Mat RenderScene(const SyntheticScene& scene) {
  cv::Mat acc(scene.height, scene.width, CV_64FC1);
  for (int y = 0; y < scene.height; ++y) {
    double* row = acc.ptr<double>(y);
    for (int x = 0; x < scene.width; ++x) {
      row[x] = scene.gain * (scene.background + scene.gradient * x / std::max(1, scene.width - 1));
    }
  }
  for (const auto& g : scene.glares) {
    const int x0 = std::max(0, static_cast<int>(g.x_px - 4 * g.sigma_x_px));
    const int x1 = std::min(scene.width - 1, static_cast<int>(g.x_px + 4 * g.sigma_x_px));
    const int y0 = std::max(0, static_cast<int>(g.y_px - 4 * g.sigma_y_px));
    const int y1 = std::min(scene.height - 1, static_cast<int>(g.y_px + 4 * g.sigma_y_px));
    for (int y = y0; y <= y1; ++y) {
      double* row = acc.ptr<double>(y);
      for (int x = x0; x <= x1; ++x) {
        const double dx = (x - g.x_px) / g.sigma_x_px;
        const double dy = (y - g.y_px) / g.sigma_y_px;
        row[x] += scene.gain * g.amplitude * std::exp(-0.5 * (dx * dx + dy * dy));
      }
    }
  }
  for (const auto& led : scene.leds) AddLed(acc, led, scene.gain);
  SyntheticRandom rng(scene.seed);
  cv::Mat out(scene.height, scene.width, CV_8UC1);
  for (int y = 0; y < scene.height; ++y) {
    const double* in = acc.ptr<double>(y);
    std::uint8_t* row = out.ptr<std::uint8_t>(y);
    for (int x = 0; x < scene.width; ++x) {
      const double v = in[x] + (scene.noise_sigma > 0 ? scene.noise_sigma * rng.Normal() : 0.0);
      row[x] = static_cast<std::uint8_t>(std::clamp(std::lround(v), 0L, 255L));
    }
  }
  for (int i = 0; i < scene.specks; ++i) {
    const int side = 1 + static_cast<int>(rng.NextU64() % static_cast<std::uint64_t>(std::max(1, scene.speck_max_px)));
    const int x = static_cast<int>(rng.NextU64() % static_cast<std::uint64_t>(scene.width - side));
    const int y = static_cast<int>(rng.NextU64() % static_cast<std::uint64_t>(scene.height - side));
    out(cv::Rect(x, y, side, side)).setTo(std::clamp(scene.speck_level, 0.0, 255.0));
  }
  return out;
}

}  // namespace navcal::testing
