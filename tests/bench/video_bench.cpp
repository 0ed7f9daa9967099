// Lossless video encoding per 640x480 frame of the paper scenario's camera: FFV1 (real captures)
// against FFVHUFF (simulated runs), the same frames in the same run. docs/camera.md quotes it.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include "core/io/lossless_video.hpp"
#include "sim/camera/camera.hpp"

namespace {

// 50 frames of a robot driving across the paper rig: sensor noise everywhere, as recorded.
const std::vector<cv::Mat>& Frames() {
  static const std::vector<cv::Mat> frames = [] {
    navcal::sim::SimulatedCamera camera(navcal::sim::CameraConfig{}, navcal::sim::SceneConfig{},
                                        navcal::sim::SensorConfig{}, 1);
    std::vector<cv::Mat> out;
    for (int k = 0; k < 50; ++k) {
      const double t = 0.04 * k;
      out.push_back(camera.Render(t, [](int, double time) {
        return navcal::core::Pose2{0.5 + 0.3 * time, 0.8 + 0.1 * std::sin(time), 0.3 * time};
      }));
    }
    return out;
  }();
  return frames;
}

void BM_Encode(benchmark::State& state) {
  const auto codec = static_cast<navcal::core::VideoCodec>(state.range(0));
  const std::string path =
      (std::filesystem::temp_directory_path() / ("navcal_video_bench_" + navcal::core::VideoCodecName(codec) + ".mkv"))
          .string();
  const std::vector<cv::Mat>& frames = Frames();
  std::size_t bytes = 0, encoded = 0;
  for (auto _ : state) {
    navcal::core::LosslessVideoWriter writer(path, 640, 480, 25.0, codec);
    for (const cv::Mat& f : frames) writer.Write(f);
    writer.Close();
    bytes += std::filesystem::file_size(path);
    encoded += frames.size();
  }
  std::filesystem::remove(path);
  state.SetLabel(navcal::core::VideoCodecName(codec));
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(encoded), benchmark::Counter::kIsRate);
  state.counters["kb_per_frame"] = static_cast<double>(bytes) / 1024.0 / static_cast<double>(encoded);
}
BENCHMARK(BM_Encode)
    ->Arg(static_cast<int>(navcal::core::VideoCodec::kFfv1))
    ->Arg(static_cast<int>(navcal::core::VideoCodec::kFfvhuff))
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
