// Simulated drive: physics, rendering on N worker threads (FrameRenderQueue) and the frames handed
// to the caller in order, for scenarios/paper_2017.yaml's first 20 s of driving. Counter
// sim_x_real_time: simulated seconds per wall second; compare threads 1 and 2 in one run
// (`build/tests/drive_bench`). The paper run's own figure is report.json `timing`.
#include <benchmark/benchmark.h>

#include <string>

#include "sim/scenario/experiment.hpp"
#include "sim/scenario/scenario.hpp"

namespace {

void BM_Drive(benchmark::State& state) {
  navcal::sim::Scenario s = navcal::sim::LoadScenario(std::string(NAVCAL_SOURCE_DIR) + "/scenarios/paper_2017.yaml");
  s.drive.operator_distance_m = 0.0;  // the route only, cut to its first two legs: ~20 s
  s.drive.route_x_mm.resize(3);
  s.drive.route_y_mm.resize(3);
  const navcal::sim::SimulatedCamera prototype(s.camera, s.scene, s.sensor, s.seed);
  double simulated = 0.0;
  for (auto _ : state) {
    navcal::sim::SimulatedCamera camera(prototype, s.seed);
    navcal::sim::DriveSink sink;
    std::int64_t frames = 0;
    sink.frame = [&frames](const navcal::sim::DriveFrame& f) { frames += f.image.empty() ? 0 : 1; };
    simulated += navcal::sim::RunDriveSession(s, camera, sink, static_cast<int>(state.range(0))).simulated_s;
    benchmark::DoNotOptimize(frames);
  }
  state.counters["sim_x_real_time"] = benchmark::Counter(simulated, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Drive)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
