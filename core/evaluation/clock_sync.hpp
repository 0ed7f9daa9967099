#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/telemetry/telemetry_log.hpp"

namespace navcal::core {

/// One telemetry line: when the robot stamped it and when the host received it.
struct ClockPair {
  double robot_time_s = 0.0;  ///< robot clock, seconds since its boot
  double host_time_s = 0.0;   ///< host receive time, seconds
};

/// host = offset_s + (1 + skew) * robot + delay, delay >= 0 (the radio never delivers early).
struct ClockFit {
  double offset_s = 0.0;           ///< host time at robot time 0 (minimum-delay line), seconds
  double skew = 0.0;               ///< rate difference, dimensionless (1e-6 = 1 ppm)
  double reference_robot_s = 0.0;  ///< robot time the line is expressed around (for precision)
  double reference_host_s = 0.0;   ///< host time of the line at reference_robot_s
  double median_delay_s = 0.0;     ///< median receive delay above the line, seconds
  double max_delay_s = 0.0;        ///< largest receive delay above the line, seconds
  std::size_t pairs = 0;           ///< pairs used
  std::size_t hull_points = 0;     ///< vertices of the lower hull
  /// Host time of a robot stamp on the minimum-delay line.
  double HostTime(double robot_time_s) const {
    return reference_host_s + (1.0 + skew) * (robot_time_s - reference_robot_s);
  }
};

/// Offset and skew from (robot, host) pairs by the lower convex hull (Moon, Skelly & Towsley
/// 1999): the line below every pair that minimises the summed delay, i.e. the hull edge over the
/// mean robot time. Needs at least 2 pairs with distinct robot times; otherwise nullopt and `why`.
std::optional<ClockFit> FitClockLowerHull(const std::vector<ClockPair>& pairs, std::string* why = nullptr);

/// Received samples in robot-clock order, one per robot time (of samples with the same stamp,
/// the first received stays): what a clock fit and the odometry are built from.
std::vector<TimedSample> InRobotTimeOrder(std::vector<TimedSample> samples);

/// (robot time, host receive time) of each sample, seconds.
std::vector<ClockPair> ClockPairs(const std::vector<TimedSample>& samples);

/// Cross-correlation settings for the remaining latency between two timed signals.
struct LatencyConfig {
  double grid_period_s = 0.01;   ///< both signals are resampled on this uniform grid, seconds
  double max_lag_s = 0.5;        ///< lags searched: [-max_lag_s, max_lag_s], seconds
  double min_overlap_s = 5.0;    ///< least common time span, seconds
  double min_correlation = 0.3;  ///< a weaker peak is refused (no usable common motion)
};

/// The lag at which signal b best matches signal a: b(t) ~ a(t - lag_s), so b is late by lag_s.
struct LatencyEstimate {
  double lag_s = 0.0;             ///< seconds, refined below one grid step with a parabola
  double peak_correlation = 0.0;  ///< normalised correlation at the integer peak, -1..1
  double grid_period_s = 0.0;     ///< resampling step used, seconds
  std::size_t samples = 0;        ///< grid samples in the overlap
};

/// Estimates the lag between two signals (for instance camera heading rate and gyro rate, or
/// camera speed and odometry speed) by normalised cross-correlation on a uniform grid, refined
/// with a parabola through the peak and its neighbours (Kalibr style). Times must increase.
std::optional<LatencyEstimate> EstimateLag(const std::vector<double>& t_a_s, const std::vector<double>& a,
                                           const std::vector<double>& t_b_s, const std::vector<double>& b,
                                           const LatencyConfig& config = {}, std::string* why = nullptr);

}  // namespace navcal::core
