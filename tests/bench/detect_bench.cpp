// Google Benchmark: marker detection speed on the synthetic frames of `navcal bench detect` (a dark
// floor with noise, 1 to 20 LEDs, dim glare and specks), against the plain OpenCV pipeline on the same
// frames, one thread.
// Run: build/tests/detect_bench (Release). `navcal bench detect` prints the same comparison.
#include <algorithm>
#include <map>
#include <tuple>
#include <vector>

#include <benchmark/benchmark.h>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/detection/marker_detector.hpp"
#include "core/detection/marker_tracker.hpp"
#include "tools/synthetic/bench_frames.hpp"

namespace {

using namespace navcal;

// The frames of `navcal bench detect`: 64 at 640 x 480, 32 at 1920 x 1080.
const std::vector<cv::Mat>& Frames(int width, int height, int leds = 1) {
  static std::map<std::tuple<int, int, int>, std::vector<cv::Mat>> cache;
  auto& frames = cache[{width, height, leds}];
  if (frames.empty()) frames = testing::BenchFrames(width, height, leds, width == 640 ? 64 : 32);
  return frames;
}

core::MarkerDetectorConfig Fixed() {
  core::MarkerDetectorConfig c;
  c.auto_threshold = false;
  c.threshold = 128;
  return c;
}

// Args: width, height, auto threshold (0/1), LEDs.
void BM_NavcalFullFrame(benchmark::State& state) {
  const auto& frames =
      Frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), static_cast<int>(state.range(3)));
  auto config = Fixed();
  config.auto_threshold = state.range(2) != 0;
  config.max_markers = std::max(config.max_markers, 2 * static_cast<int>(state.range(3)) + 4);
  core::MarkerDetector detector(config);
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(detector.Detect(frames[i++ % frames.size()]).markers.size());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_NavcalFullFrame)
    ->Args({640, 480, 0, 1})
    ->Args({640, 480, 1, 1})
    ->Args({1920, 1080, 0, 1})
    ->Args({1920, 1080, 1, 1})
    ->Args({640, 480, 0, 10})
    ->Args({1920, 1080, 1, 20});

// Args: width, height, auto threshold (0/1), LEDs (= tracks).
void BM_NavcalTracking(benchmark::State& state) {
  const int leds = static_cast<int>(state.range(3));
  const auto& frames = Frames(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)), leds);
  auto config = Fixed();
  config.auto_threshold = state.range(2) != 0;
  config.max_markers = std::max(config.max_markers, 2 * leds + 4);  // spare candidates, as `navcal detect` sets it
  core::MarkerTrackerConfig tracker_config;
  tracker_config.max_markers = leds;
  core::MarkerTracker tracker(config, tracker_config);
  std::int64_t i = 0;
  std::int64_t full = 0;
  std::int64_t markers = 0;
  for (auto _ : state) {
    const auto& f = frames[static_cast<std::size_t>(i) % frames.size()];
    const auto r = tracker.Process(f, i, static_cast<double>(i) / 25.0);
    full += r.full_frame_search;
    markers += static_cast<std::int64_t>(r.markers.size());
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
  // A check that tracking did its job: every marker every frame, the whole frame searched rarely.
  state.counters["markers"] = benchmark::Counter(static_cast<double>(markers), benchmark::Counter::kAvgIterations);
  state.counters["full_frame"] = benchmark::Counter(static_cast<double>(full), benchmark::Counter::kAvgIterations);
}
BENCHMARK(BM_NavcalTracking)
    ->Args({640, 480, 0, 1})
    ->Args({1920, 1080, 0, 1})
    ->Args({640, 480, 0, 10})
    ->Args({640, 480, 1, 10})
    ->Args({1920, 1080, 1, 20});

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
