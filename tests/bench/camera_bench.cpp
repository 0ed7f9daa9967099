// Finished 640x480 frames per second of the simulated camera for the paper scenario: one robot
// driving at 0.3 m/s and turning, default camera, scene and sensor (motion blur on). Target
// (issue 5): >= 300 frames/s on 2 cores. Construction (the one static render) is not timed.
#include <benchmark/benchmark.h>

#include <cmath>

#include "sim/camera/camera.hpp"

namespace {

navcal::core::Pose2 Driving(double t) {
  return {0.4 + 0.3 * t - 1.4 * std::floor(0.3 * t / 1.4), 0.8 + 0.2 * std::sin(0.5 * t), 0.4 * t};
}

void BM_PaperFrame(benchmark::State& state) {
  navcal::sim::SceneConfig scene;
  scene.robots = static_cast<int>(state.range(0));
  navcal::sim::SimulatedCamera camera(navcal::sim::CameraConfig{}, scene, navcal::sim::SensorConfig{}, 1);
  double t = 0.0;
  for (auto _ : state) {
    cv::Mat frame = camera.Render(t, [](int robot, double time) { return Driving(time + 3.0 * robot); });
    benchmark::DoNotOptimize(frame.data);
    t += 0.04;
  }
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_PaperFrame)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
