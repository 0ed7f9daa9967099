#include "core/evaluation/calibration_share.hpp"

#include <cmath>
#include <random>
#include <vector>

#include "core/calibration/floor_model_draws.hpp"

namespace navcal::core {

std::optional<double> CalibrationRateStd(const CameraTrack& camera, const FloorModel& model,
                                         const EvaluationResult& base, const EvaluationConfig& config, int draws,
                                         std::uint64_t seed) {
  if (!base.drift.rate || camera.points.size() < 2 || draws < 2) return std::nullopt;
  std::vector<Eigen::Vector2d> pixels;
  for (const auto& p : camera.points) pixels.emplace_back(p.marker.px, p.marker.py);
  const FloorModelErrorDraws errors(model, pixels);
  if (!errors.Valid()) return std::nullopt;
  std::mt19937_64 rng(seed);
  const int n = errors.Count() > 0 ? static_cast<int>(errors.Count()) : draws;
  std::vector<double> rates;
  for (int d = 0; d < n; ++d) {
    const std::vector<Eigen::Vector2d> delta = errors.Draw(static_cast<std::size_t>(d), rng);
    // The track as CameraTracker::Finish builds it (repeated times dropped), moved by the draw.
    std::vector<TimedPose> poses;
    for (std::size_t i = 0; i < camera.points.size(); ++i) {
      const TrackPoint& p = camera.points[i];
      if (!poses.empty() && p.t_s <= poses.back().t_s) continue;
      const Eigen::Vector2d at = p.point_in_floor_m + delta[i];
      poses.push_back({p.t_s, at.x(), at.y(), 0.0});
    }
    if (const auto rate = RemeasureDriftRate(base, Trajectory(std::move(poses), false), config)) rates.push_back(*rate);
  }
  if (rates.size() < 2 || rates.size() * 2 < static_cast<std::size_t>(n)) return std::nullopt;
  // About the measured rate, not about the draws' mean: the rate is the slope of an error's
  // length, so calibration noise shifts it upwards as well as spreading it (on quick.yaml the
  // refits' mean lies 0.05-0.09 mm/m above the rate they start from), and that shift is part of
  // what the calibration does to the figure.
  double sum = 0.0;
  for (const double r : rates) sum += (r - *base.drift.rate) * (r - *base.drift.rate);
  return std::sqrt(sum / static_cast<double>(rates.size()));
}

}  // namespace navcal::core
