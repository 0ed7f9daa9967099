// navcal bench detect [--json]: detection speed against the plain OpenCV pipeline (threshold +
// connectedComponentsWithStats + the same size filter), one thread, the same synthetic frames,
// measured in the same run; rates are frames per second of the thread's CPU time.
#include <cmath>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/detection/marker_detector.hpp"
#include "core/detection/marker_tracker.hpp"
#include "tools/commands/command.hpp"
#include "tools/synthetic/synthetic_led.hpp"

namespace navcal::tools {
namespace {

constexpr int kThreshold = 128;  // the fixed level both pipelines use
constexpr int kMinSizePx = 5;    // the paper's size rule, in both pipelines

struct BenchOptions {
  bool json = false;
  double seconds = 0.4;  // per measurement
};

// Realistic frames: a dark floor with sensor noise and a lighting gradient, LEDs moving on circles
// (so that tracking follows a smooth path and the frame sequence loops without a jump), a few dim
// glare patches and bright dust specks below the size rule.
std::vector<cv::Mat> MakeFrames(int width, int height, int leds, int count) {
  std::vector<cv::Mat> frames;
  const double scale = width / 640.0;
  for (int f = 0; f < count; ++f) {
    testing::SyntheticScene scene;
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
      const double cy = height * (leds == 1 ? 0.5 : (i < 5 ? 0.3 : 0.7));
      // About 4 px per frame for one LED, 2 px for ten (their circles must not touch).
      const double r = (leds == 1 ? 4.0 : 2.0) * count / (2.0 * M_PI);
      scene.leds.push_back(
          {cx + r * std::cos(phase), cy + r * std::sin(phase), 4.0, 300.0, testing::LedProfile::kGaussian});
    }
    frames.push_back(testing::RenderScene(scene));
  }
  return frames;
}

struct Timing {
  double fps = 0.0;
  double mean_markers = 0.0;  // markers found per frame: a check that the pipeline did its job
};

// CPU time of the calling thread, seconds: what the pipeline costs, whatever else the machine runs
// (wall-clock figures on a shared machine move with its load, by tens of per cent).
double ThreadCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Runs `body` over the frames, looping, for at least `seconds` of the thread's CPU time.
template <typename Body>
Timing Measure(const std::vector<cv::Mat>& frames, double seconds, Body body) {
  std::int64_t index = 0;  // frame index passed on: increasing, as in a real stream (tracking relies on it)
  std::int64_t processed = 0;
  std::int64_t found = 0;
  for (const auto& frame : frames) body(frame, index++);  // warm-up: caches, allocations, first lock
  const double start = ThreadCpuSeconds();
  double elapsed = 0.0;
  do {
    for (const auto& frame : frames) found += body(frame, index++);
    processed += static_cast<std::int64_t>(frames.size());
    elapsed = ThreadCpuSeconds() - start;
  } while (elapsed < seconds);
  return {static_cast<double>(processed) / elapsed, static_cast<double>(found) / static_cast<double>(processed)};
}

struct Figures {
  Timing navcal, navcal_track, opencv, navcal_auto;
  int frames = 0;
  int width = 0, height = 0, leds = 0;
};

Figures Run(int width, int height, int leds, int count, double seconds) {
  Figures fig;
  fig.frames = count;
  fig.width = width;
  fig.height = height;
  fig.leds = leds;
  const auto frames = MakeFrames(width, height, leds, count);

  core::MarkerDetectorConfig config;
  config.auto_threshold = false;
  config.threshold = kThreshold;
  config.min_width_px = config.min_height_px = kMinSizePx;
  core::MarkerDetector detector(config);
  fig.navcal = Measure(frames, seconds, [&](const cv::Mat& f, std::int64_t) {
    return static_cast<std::int64_t>(detector.Detect(f).markers.size());
  });

  core::MarkerDetectorConfig auto_config = config;
  auto_config.auto_threshold = true;
  core::MarkerDetector auto_detector(auto_config);
  fig.navcal_auto = Measure(frames, seconds, [&](const cv::Mat& f, std::int64_t) {
    return static_cast<std::int64_t>(auto_detector.Detect(f).markers.size());
  });

  core::MarkerTrackerConfig tracker_config;
  tracker_config.max_markers = leds;
  auto tracker = std::make_unique<core::MarkerTracker>(config, tracker_config);
  fig.navcal_track = Measure(frames, seconds, [&](const cv::Mat& f, std::int64_t i) {
    return static_cast<std::int64_t>(tracker->Process(f, i, static_cast<double>(i) / 25.0).markers.size());
  });

  cv::Mat binary, labels, stats, centroids;
  fig.opencv = Measure(frames, seconds, [&](const cv::Mat& f, std::int64_t) {
    cv::threshold(f, binary, kThreshold - 1, 255, cv::THRESH_BINARY);  // >= kThreshold, as navcal
    const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
    std::int64_t markers = 0;
    for (int i = 1; i < n; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_WIDTH) >= kMinSizePx && stats.at<int>(i, cv::CC_STAT_HEIGHT) >= kMinSizePx) {
        ++markers;
      }
    }
    return markers;
  });
  return fig;
}

nlohmann::json ToJson(const Figures& f) {
  return {{"navcal_fps", f.navcal.fps},
          {"navcal_track_fps", f.navcal_track.fps},
          {"navcal_auto_fps", f.navcal_auto.fps},
          {"opencv_fps", f.opencv.fps},
          {"speedup", f.navcal.fps / f.opencv.fps},
          {"frames", f.frames},
          {"width", f.width},
          {"height", f.height},
          {"leds", f.leds},
          {"markers_per_frame",
           {{"navcal", f.navcal.mean_markers},
            {"navcal_track", f.navcal_track.mean_markers},
            {"navcal_auto", f.navcal_auto.mean_markers},
            {"opencv", f.opencv.mean_markers}}}};
}

void PrintText(const std::string& name, const Figures& f) {
  std::printf("%-22s %5dx%-5d %2d LED  navcal %9.0f fps  track %9.0f fps  auto %9.0f fps  OpenCV %8.0f fps  %5.1fx\n",
              name.c_str(), f.width, f.height, f.leds, f.navcal.fps, f.navcal_track.fps, f.navcal_auto.fps,
              f.opencv.fps, f.navcal.fps / f.opencv.fps);
}

int RunBench(const BenchOptions& o) {
  cv::setNumThreads(1);  // single thread for both pipelines
  const double s = o.seconds;
  const Figures vga = Run(640, 480, 1, 64, s);
  const Figures hd = Run(1920, 1080, 1, 32, s);
  const Figures ten = Run(640, 480, 10, 64, s);
  if (o.json) {
    nlohmann::json j = ToJson(vga);
    j["threads"] = 1;
    j["threshold"] = kThreshold;
    j["hd_1920x1080"] = ToJson(hd);
    j["ten_markers"] = ToJson(ten);
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("single thread, fixed threshold %d, size rule %d px, the same frames for every pipeline\n", kThreshold,
                kMinSizePx);
    PrintText("640x480, 1 LED", vga);
    PrintText("1920x1080, 1 LED", hd);
    PrintText("640x480, 10 LEDs", ten);
  }
  return 0;
}

}  // namespace

void AddBenchCommand(CLI::App& app, CommandRun* run) {
  auto o = std::make_shared<BenchOptions>();
  CLI::App* bench = app.add_subcommand("bench", Describe("bench"));
  bench->require_subcommand(1);
  CLI::App* cmd = bench->add_subcommand("detect", "detection speed against the plain OpenCV pipeline, one run");
  cmd->add_flag("--json", o->json, "print {navcal_fps, navcal_track_fps, opencv_fps, frames, ...} as JSON");
  cmd->add_option("--seconds", o->seconds, "time per measurement (default 0.4 s)")->check(CLI::PositiveNumber);
  cmd->callback([o, run] { *run = [o] { return RunBench(*o); }; });
}

}  // namespace navcal::tools
