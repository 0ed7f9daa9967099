#include "tools/synthetic/bench_frames.hpp"

#include <cmath>
#include <cstdint>

#include "tools/synthetic/synthetic_led.hpp"

namespace navcal::testing {

std::vector<cv::Mat> BenchFrames(int width, int height, int leds, int count) {
  std::vector<cv::Mat> frames;
  const double scale = width / 640.0;
  const int rows = (leds + 4) / 5;
  for (int f = 0; f < count; ++f) {
    SyntheticScene scene;
    scene.width = width;
    scene.height = height;
    scene.background = 22.0;
    scene.gradient = 12.0;
    scene.noise_sigma = 2.5;
    scene.specks = static_cast<int>(40 * scale * scale);
    scene.speck_max_px = 3;
    scene.seed = 1000 + static_cast<std::uint64_t>(f);
    scene.glares.push_back({0.25 * width, 0.3 * height, 18.0 * scale, 9.0 * scale, 45.0});
    scene.glares.push_back({0.7 * width, 0.75 * height, 10.0 * scale, 10.0 * scale, 60.0});
    scene.glares.push_back({0.85 * width, 0.2 * height, 30.0 * scale, 14.0 * scale, 35.0});
    for (int i = 0; i < leds; ++i) {
      const double phase = 2.0 * M_PI * (static_cast<double>(f) / count + static_cast<double>(i) / leds);
      const double cx = width * (0.2 + 0.6 * ((i % 5) + 0.5) / 5.0);
      const double cy = height * (0.1 + 0.8 * ((i / 5) + 0.5) / rows);  // 1 LED: 0.5; 10 LEDs: 0.3, 0.7
      // About 4 px per frame for one LED, 2 px for more (their circles must not touch).
      const double r = (leds == 1 ? 4.0 : 2.0) * count / (2.0 * M_PI);
      scene.leds.push_back({cx + r * std::cos(phase), cy + r * std::sin(phase), 4.0, 300.0, LedProfile::kGaussian});
    }
    frames.push_back(RenderScene(scene));
  }
  return frames;
}

}  // namespace navcal::testing
