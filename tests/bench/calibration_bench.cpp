// Floor calibration speed: every model (polynomial orders 1..8, radial, radial5, radial5 with
// corrections of order 2..4) with closed-form leave-one-out, on reference tables of 18 to 2,000
// points. Run: build/tests/calibration_bench (docs/calibration.md quotes it).
#include <cmath>
#include <random>

#include <benchmark/benchmark.h>

#include "core/calibration/floor_calibration.hpp"

namespace {

using navcal::core::ReferencePoint;

// A pinhole 2.644 m above the floor with f = 760 px and barrel distortion k1 = -0.2, slight tilt:
// the paper's rig, written out here so that the bench needs no test helpers.
Eigen::Vector2d Project(const Eigen::Vector2d& floor_m) {
  const double tilt = 0.02, c = std::cos(tilt), s = std::sin(tilt);
  const Eigen::Vector3d p(floor_m.x() - 1.115, floor_m.y() - 0.815, 2.644);
  const Eigen::Vector3d q(p.x(), c * p.y() - s * p.z(), s * p.y() + c * p.z());
  const double x = q.x() / q.z(), y = q.y() / q.z(), d = 1.0 - 0.2 * (x * x + y * y);
  return {320.0 + 760.0 * x * d, 240.0 + 760.0 * y * d};
}

std::vector<ReferencePoint> Grid(int columns, int rows) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> noise(-0.2, 0.2);
  std::vector<ReferencePoint> points;
  for (int r = 0; r < rows; ++r) {
    for (int col = 0; col < columns; ++col) {
      const Eigen::Vector2d floor(0.2 + 1.8 * col / (columns - 1.0), 0.25 + 1.15 * r / (rows - 1.0));
      points.push_back(
          {std::to_string(points.size() + 1), Project(floor) + Eigen::Vector2d(noise(rng), noise(rng)), floor});
    }
  }
  return points;
}

void BM_CalibrateFloor(benchmark::State& state) {
  const auto points = Grid(static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
  for (auto _ : state) {
    auto result = navcal::core::CalibrateFloor(points, navcal::core::FloorCalibrationConfig{});
    benchmark::DoNotOptimize(result);
  }
  state.counters["points"] = static_cast<double>(points.size());
}
BENCHMARK(BM_CalibrateFloor)
    ->Args({6, 3})
    ->Args({12, 9})
    ->Args({25, 20})
    ->Args({50, 40})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
