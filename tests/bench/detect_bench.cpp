// Google Benchmark: marker detection speed on synthetic frames (a dark floor with noise, one LED,
// dim glare and specks), against the plain OpenCV pipeline on the same frames, one thread.
// Run: build/tests/detect_bench (Release). `navcal bench detect` prints the same comparison.
#include <cmath>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/detection/marker_detector.hpp"
#include "core/detection/marker_tracker.hpp"
#include "tools/synthetic/synthetic_led.hpp"

namespace {

using namespace navcal;

const std::vector<cv::Mat>& Frames(int width, int height) {
  static std::vector<cv::Mat> vga, hd;
  auto& frames = width == 640 ? vga : hd;
  if (frames.empty()) {
    const int count = 32;
    for (int f = 0; f < count; ++f) {
      testing::SyntheticScene scene;
      scene.width = width;
      scene.height = height;
      scene.background = 22.0;
      scene.gradient = 12.0;
      scene.noise_sigma = 2.5;
      scene.specks = 40 * width / 640;
      scene.speck_max_px = 3;
      scene.seed = 500 + static_cast<std::uint64_t>(f);
      scene.glares.push_back({0.25 * width, 0.3 * height, 18.0, 9.0, 45.0});
      scene.glares.push_back({0.7 * width, 0.75 * height, 10.0, 10.0, 60.0});
      const double phase = 2.0 * M_PI * f / count;
      const double r = 4.0 * count / (2.0 * M_PI);  // 4 px per frame
      scene.leds.push_back({0.5 * width + r * std::cos(phase), 0.5 * height + r * std::sin(phase), 4.0, 300.0,
                            testing::LedProfile::kGaussian});
      frames.push_back(testing::RenderScene(scene));
    }
  }
  return frames;
}

core::MarkerDetectorConfig Fixed() {
  core::MarkerDetectorConfig c;
  c.auto_threshold = false;
  c.threshold = 128;
  return c;
}

void BM_NavcalFullFrame(benchmark::State& state) {
  const auto& frames = Frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  auto config = Fixed();
  config.auto_threshold = state.range(2) != 0;
  core::MarkerDetector detector(config);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector.Detect(frames[i++ % frames.size()]).markers.size());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_NavcalFullFrame)->Args({640, 480, 0})->Args({640, 480, 1})->Args({1920, 1080, 0});

void BM_NavcalTracking(benchmark::State& state) {
  const auto& frames = Frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  core::MarkerTracker tracker(Fixed());
  std::int64_t i = 0;
  for (auto _ : state) {
    const auto& f = frames[static_cast<std::size_t>(i) % frames.size()];
    benchmark::DoNotOptimize(tracker.Process(f, i, static_cast<double>(i) / 25.0).markers.size());
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_NavcalTracking)->Args({640, 480})->Args({1920, 1080});

void BM_OpenCvPipeline(benchmark::State& state) {
  cv::setNumThreads(1);
  const auto& frames = Frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  cv::Mat binary, labels, stats, centroids;
  std::size_t i = 0;
  for (auto _ : state) {
    cv::threshold(frames[i++ % frames.size()], binary, 127, 255, cv::THRESH_BINARY);
    const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
    int markers = 0;
    for (int k = 1; k < n; ++k) {
      markers += stats.at<int>(k, cv::CC_STAT_WIDTH) >= 5 && stats.at<int>(k, cv::CC_STAT_HEIGHT) >= 5;
    }
    benchmark::DoNotOptimize(markers);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_OpenCvPipeline)->Args({640, 480})->Args({1920, 1080});

}  // namespace

BENCHMARK_MAIN();
