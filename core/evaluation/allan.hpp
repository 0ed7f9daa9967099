#pragma once

#include <optional>
#include <vector>

namespace navcal::core {

/// One point of an Allan deviation curve.
struct AllanPoint {
  double tau_s = 0.0;     ///< averaging time, seconds
  double adev = 0.0;      ///< Allan deviation, in the signal's unit (rad/s for a gyro)
  std::size_t terms = 0;  ///< overlapping differences averaged
};

/// Overlapping Allan deviation of a rate signal sampled uniformly every `period_s`, at averaging
/// times m * period_s for m spaced `points_per_decade` per decade up to n / 3:
/// theta_k = period * sum_{i<k} w_i, sigma^2(tau) = sum_k (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2
/// / (2 tau^2 (N - 2m)) (IEEE Std 952).
std::vector<AllanPoint> AllanDeviation(const std::vector<double>& rate, double period_s, int points_per_decade = 8);

/// Noise figures read off an Allan curve of a gyro.
struct GyroNoise {
  std::optional<double> angle_random_walk;       ///< N: the -1/2 slope line at tau = 1 s, rad/s/sqrt(Hz) = rad/sqrt(s)
  std::optional<double> bias_instability;        ///< min(sigma) / 0.664, rad/s
  std::optional<double> bias_instability_tau_s;  ///< where the minimum lies, seconds
};

/// Angle random walk from the shortest averaging times (fit of sigma sqrt(tau) over the points
/// with tau below a tenth of the longest), bias instability from the curve's minimum.
GyroNoise GyroNoiseFromAllan(const std::vector<AllanPoint>& curve);

}  // namespace navcal::core
