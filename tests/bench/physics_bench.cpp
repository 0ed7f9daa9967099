// Speed of the simulated robot without rendering: physics (Box2D + drive train), firmware,
// IMU and radio, driven by the operator. The issue asks for >= 500x real time on one core:
// the `real_time_factor` counter is simulated seconds per CPU second (CPU time, so that other
// processes on a shared machine do not count against it).
#include <memory>

#include <benchmark/benchmark.h>

#include "sim/robot/robot_simulation.hpp"

namespace navcal::sim {
namespace {

void BM_RobotSimulationOperatorDrive(benchmark::State& state) {
  const double simulated_s = 10.0;
  double total_simulated_s = 0.0;
  for (auto _ : state) {
    RobotSimulation sim(RobotConfig{}, 1, {1.1, 0.8, 0.0});
    OperatorConfig op;
    op.distance_m = 1e9;  // never done within the run
    sim.SetDriver(std::make_unique<OperatorDriver>(op, 1));
    sim.Run(simulated_s);
    benchmark::DoNotOptimize(sim.TakeArrivedLines());
    total_simulated_s += sim.time_s();
  }
  state.counters["real_time_factor"] = benchmark::Counter(total_simulated_s, benchmark::Counter::kIsRate);
  state.counters["steps_per_s"] =
      benchmark::Counter(total_simulated_s / RobotConfig{}.step_s, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RobotSimulationOperatorDrive)->Unit(benchmark::kMillisecond);

void BM_WorldStepOnly(benchmark::State& state) {
  World world(RobotConfig{}, 1, {1.1, 0.8, 0.0});
  for (auto _ : state) {
    world.Step({0.01, 0.012});
    benchmark::DoNotOptimize(world.AxlePose());
  }
}
BENCHMARK(BM_WorldStepOnly);

}  // namespace
}  // namespace navcal::sim

BENCHMARK_MAIN();
