// navcal bench detect [--json]: detection speed against the plain OpenCV pipeline (threshold +
// connectedComponentsWithStats + the same size filter), one thread, the same synthetic frames,
// measured in the same run, the pipelines interleaved; rates are frames per second of the thread's CPU time.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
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
#include "tools/synthetic/bench_frames.hpp"

namespace navcal::tools {
namespace {

constexpr int kThreshold = 128;          // the fixed level both pipelines use
constexpr int kMinSizePx = 5;            // the paper's size rule, in both pipelines
constexpr double kScaleCameraHz = 60.0;  // the scale case: 20 robots under a 1080p camera at 60 Hz

struct BenchOptions {
  bool json = false;
  double seconds = 0.4;  // per measurement
};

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

// A pipeline under measurement: `run(n)` takes the next n frames of the looped sequence (markers
// found), and what its frames have cost so far.
struct Pipeline {
  std::function<std::int64_t(std::int64_t n)> run;
  double cpu_s = 0.0;
  std::int64_t processed = 0;
  std::int64_t found = 0;
  std::int64_t chunk = 1;  // frames between two reads of the clock: about kChunkS of them
  Timing timing() const {
    return {static_cast<double>(processed) / cpu_s, static_cast<double>(found) / static_cast<double>(processed)};
  }
};

// The frames looped through `body`, the body inlined in the loop (one indirect call a chunk). The
// frame index passed on increases, as in a real stream (tracking relies on it).
template <typename Body>
Pipeline PipelineOf(const std::vector<cv::Mat>& frames, Body body) {
  Pipeline p;
  p.run = [&frames, body, index = std::int64_t{0}, at = std::size_t{0}](std::int64_t n) mutable {
    std::int64_t found = 0;
    for (std::int64_t k = 0; k < n; ++k) {
      found += body(frames[at], index++);
      if (++at == frames.size()) at = 0;
    }
    return found;
  };
  return p;
}

// Runs the pipelines in turn, a slice of kSliceS of the thread's CPU time each, until each has had
// `seconds`. Interleaved, they share the machine's quiet and loaded moments alike: on a shared
// machine the speed of one thread changes by tens of per cent from one second to the next, and
// pipelines timed one after the other would give ratios of two moments. A slice is made of chunks
// of frames of about kChunkS each (the clock is read between chunks), sized from a warm-up pass.
void MeasureTogether(std::vector<Pipeline>& pipelines, std::size_t frames, double seconds) {
  constexpr double kSliceS = 0.02;
  constexpr double kChunkS = 0.002;
  for (auto& p : pipelines) {  // warm-up: caches, allocations, first lock; the frame cost
    const double start = ThreadCpuSeconds();
    p.run(static_cast<std::int64_t>(frames));
    const double per_frame = (ThreadCpuSeconds() - start) / static_cast<double>(frames);
    p.chunk = std::max<std::int64_t>(1, static_cast<std::int64_t>(kChunkS / std::max(per_frame, 1e-9)));
  }
  const int slices = std::max(1, static_cast<int>(std::ceil(seconds / kSliceS)));
  for (int slice = 0; slice < slices; ++slice) {
    for (auto& p : pipelines) {
      const double start = ThreadCpuSeconds();
      double elapsed = 0.0;
      do {
        p.found += p.run(p.chunk);
        p.processed += p.chunk;
        elapsed = ThreadCpuSeconds() - start;
      } while (elapsed < kSliceS);
      p.cpu_s += elapsed;
    }
  }
}

struct Figures {
  Timing navcal, navcal_track, opencv, navcal_auto;
  Timing navcal_track_auto;  // the tracker on the default detector (auto threshold): what `navcal detect` runs
  int frames = 0;
  int width = 0, height = 0, leds = 0;
  double camera_hz = 25.0;  // frame times t = i / camera_hz
};

Figures Run(int width, int height, int leds, int count, double seconds, double camera_hz = 25.0) {
  Figures fig;
  fig.frames = count;
  fig.width = width;
  fig.height = height;
  fig.leds = leds;
  fig.camera_hz = camera_hz;
  const auto frames = testing::BenchFrames(width, height, leds, count);

  core::MarkerDetectorConfig config;
  config.auto_threshold = false;
  config.threshold = kThreshold;
  config.min_width_px = config.min_height_px = kMinSizePx;
  config.max_markers = std::max(config.max_markers, 2 * leds + 4);  // spare candidates, as `navcal detect` sets it
  core::MarkerDetector detector(config);
  core::MarkerDetectorConfig auto_config = config;
  auto_config.auto_threshold = true;
  core::MarkerDetector auto_detector(auto_config);
  core::MarkerTrackerConfig tracker_config;
  tracker_config.max_markers = leds;
  auto tracker = std::make_unique<core::MarkerTracker>(config, tracker_config);
  auto auto_tracker = std::make_unique<core::MarkerTracker>(auto_config, tracker_config);
  cv::Mat binary, labels, stats, centroids;
  std::vector<Pipeline> pipelines;
  pipelines.push_back(PipelineOf(frames, [&](const cv::Mat& f, std::int64_t) {
    return static_cast<std::int64_t>(detector.Detect(f).markers.size());
  }));
  pipelines.push_back(PipelineOf(frames, [&](const cv::Mat& f, std::int64_t) {
    return static_cast<std::int64_t>(auto_detector.Detect(f).markers.size());
  }));
  pipelines.push_back(PipelineOf(frames, [&](const cv::Mat& f, std::int64_t i) {
    return static_cast<std::int64_t>(tracker->Process(f, i, static_cast<double>(i) / camera_hz).markers.size());
  }));
  pipelines.push_back(PipelineOf(frames, [&](const cv::Mat& f, std::int64_t i) {
    return static_cast<std::int64_t>(auto_tracker->Process(f, i, static_cast<double>(i) / camera_hz).markers.size());
  }));
  pipelines.push_back(PipelineOf(frames, [&](const cv::Mat& f, std::int64_t) {
    cv::threshold(f, binary, kThreshold - 1, 255, cv::THRESH_BINARY);  // >= kThreshold, as navcal
    const int n = cv::connectedComponentsWithStats(binary, labels, stats, centroids, 8, CV_32S);
    std::int64_t markers = 0;
    for (int i = 1; i < n; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_WIDTH) >= kMinSizePx && stats.at<int>(i, cv::CC_STAT_HEIGHT) >= kMinSizePx) {
        ++markers;
      }
    }
    return markers;
  }));
  MeasureTogether(pipelines, frames.size(), seconds);
  fig.navcal = pipelines[0].timing();
  fig.navcal_auto = pipelines[1].timing();
  fig.navcal_track = pipelines[2].timing();
  fig.navcal_track_auto = pipelines[3].timing();
  fig.opencv = pipelines[4].timing();
  return fig;
}

nlohmann::json ToJson(const Figures& f) {
  return {{"navcal_fps", f.navcal.fps},
          {"navcal_track_fps", f.navcal_track.fps},
          {"navcal_auto_fps", f.navcal_auto.fps},
          {"navcal_track_auto_fps", f.navcal_track_auto.fps},
          {"opencv_fps", f.opencv.fps},
          {"speedup", f.navcal.fps / f.opencv.fps},
          {"auto_over_fixed", f.navcal_auto.fps / f.navcal.fps},
          {"track_over_full", f.navcal_track.fps / f.navcal.fps},
          {"frames", f.frames},
          {"width", f.width},
          {"height", f.height},
          {"leds", f.leds},
          {"markers_per_frame",
           {{"navcal", f.navcal.mean_markers},
            {"navcal_track", f.navcal_track.mean_markers},
            {"navcal_auto", f.navcal_auto.mean_markers},
            {"navcal_track_auto", f.navcal_track_auto.mean_markers},
            {"opencv", f.opencv.mean_markers}}}};
}

// Whether one core keeps up with the camera: margin = frames per second of CPU / camera rate.
nlohmann::json KeepsUp(const Figures& f) {
  nlohmann::json j = ToJson(f);
  j["camera_hz"] = f.camera_hz;
  const auto margin = [&](const Timing& t) { return t.fps / f.camera_hz; };
  j["margin"] = {{"track", margin(f.navcal_track)},
                 {"track_auto", margin(f.navcal_track_auto)},
                 {"full_auto", margin(f.navcal_auto)}};
  j["keeps_up"] = {{"track", margin(f.navcal_track) >= 1.0},
                   {"track_auto", margin(f.navcal_track_auto) >= 1.0},
                   {"full_auto", margin(f.navcal_auto) >= 1.0}};
  return j;
}

void PrintText(const std::string& name, const Figures& f) {
  std::printf(
      "%-22s %5dx%-5d %2d LED  navcal %9.0f fps  track %9.0f fps  auto %9.0f fps (%3.0f %%)  track auto %9.0f fps  "
      "OpenCV %8.0f fps  %5.1fx\n",
      name.c_str(), f.width, f.height, f.leds, f.navcal.fps, f.navcal_track.fps, f.navcal_auto.fps,
      100.0 * f.navcal_auto.fps / f.navcal.fps, f.navcal_track_auto.fps, f.opencv.fps, f.navcal.fps / f.opencv.fps);
}

int RunBench(const BenchOptions& o) {
  cv::setNumThreads(1);  // single thread for both pipelines
  const double s = o.seconds;
  const Figures vga = Run(640, 480, 1, 64, s);
  const Figures hd = Run(1920, 1080, 1, 32, s);
  const Figures ten = Run(640, 480, 10, 64, s);
  const Figures scale = Run(1920, 1080, 20, 32, s, kScaleCameraHz);
  if (o.json) {
    nlohmann::json j = ToJson(vga);
    j["threads"] = 1;
    j["threshold"] = kThreshold;
    j["hd_1920x1080"] = ToJson(hd);
    j["ten_markers"] = ToJson(ten);
    j["auto_over_fixed_1080p"] = hd.navcal_auto.fps / hd.navcal.fps;
    j["track10_over_full"] = ten.navcal_track.fps / ten.navcal.fps;
    j["scale_20_1080p"] = KeepsUp(scale);
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("single thread, fixed threshold %d, size rule %d px, the same frames for every pipeline\n", kThreshold,
                kMinSizePx);
    PrintText("640x480, 1 LED", vga);
    PrintText("1920x1080, 1 LED", hd);
    PrintText("640x480, 10 LEDs", ten);
    PrintText("1920x1080, 20 LEDs", scale);
    std::printf(
        "20 LEDs at 1920x1080, %.0f Hz camera, one core: margin (fps / camera rate) track %.0fx, track auto "
        "%.0fx, full frame auto %.0fx\n",
        kScaleCameraHz, scale.navcal_track.fps / kScaleCameraHz, scale.navcal_track_auto.fps / kScaleCameraHz,
        scale.navcal_auto.fps / kScaleCameraHz);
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
