#include "core/evaluation/clock_sync.hpp"

#include <algorithm>
#include <cmath>

namespace navcal::core {

namespace {

void Say(std::string* why, const std::string& text) {
  if (why) *why = text;
}

/// Linear interpolation of (t, v) on a uniform grid t0 + k * dt, k < count.
std::vector<double> Resample(const std::vector<double>& t, const std::vector<double>& v, double t0, double dt,
                             std::size_t count) {
  std::vector<double> out(count, 0.0);
  std::size_t j = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const double tk = t0 + dt * static_cast<double>(k);
    while (j + 2 < t.size() && t[j + 1] < tk) ++j;
    const double u = std::clamp((tk - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0);
    out[k] = v[j] + u * (v[j + 1] - v[j]);
  }
  return out;
}

/// Pearson correlation of a[i] with b[i + lag] over the indices where both exist.
double CorrelationAtLag(const std::vector<double>& a, const std::vector<double>& b, long lag) {
  const long n = static_cast<long>(a.size());
  const long lo = std::max(0L, -lag), hi = std::min(n, n - lag);
  if (hi - lo < 3) return 0.0;
  double sa = 0, sb = 0;
  for (long i = lo; i < hi; ++i) sa += a[i], sb += b[i + lag];
  const double m = static_cast<double>(hi - lo);
  const double ma = sa / m, mb = sb / m;
  double sab = 0, saa = 0, sbb = 0;
  for (long i = lo; i < hi; ++i) {
    const double da = a[i] - ma, db = b[i + lag] - mb;
    sab += da * db, saa += da * da, sbb += db * db;
  }
  if (saa <= 0.0 || sbb <= 0.0) return 0.0;
  return sab / std::sqrt(saa * sbb);
}

}  // namespace

// The pairs (r_i, h_i) satisfy h_i = a + b r_i + d_i with d_i >= 0. Minimising sum d_i over lines
// below every pair is a linear programme whose optimum maximises a + b * mean(r): the line through
// the lower-hull edge that spans the mean robot time.
std::optional<ClockFit> FitClockLowerHull(const std::vector<ClockPair>& pairs, std::string* why) {
  if (pairs.size() < 2) {
    Say(why, "clock sync needs at least 2 telemetry samples, got " + std::to_string(pairs.size()));
    return std::nullopt;
  }
  // Centre the numbers: robot clocks count microseconds since boot, host clocks since 1970.
  std::vector<ClockPair> p = pairs;
  std::sort(p.begin(), p.end(), [](const ClockPair& x, const ClockPair& y) {
    return x.robot_time_s < y.robot_time_s || (x.robot_time_s == y.robot_time_s && x.host_time_s < y.host_time_s);
  });
  const double r0 = p.front().robot_time_s, h0 = p.front().host_time_s;
  double mean_r = 0.0;
  for (const auto& q : p) mean_r += q.robot_time_s - r0;
  mean_r /= static_cast<double>(p.size());
  if (p.back().robot_time_s == p.front().robot_time_s) {
    Say(why, "clock sync: every telemetry sample has the same robot time");
    return std::nullopt;
  }
  // Andrew's monotone chain, lower hull only.
  std::vector<std::pair<double, double>> hull;
  for (const auto& q : p) {
    const double x = q.robot_time_s - r0, y = q.host_time_s - h0;
    if (!hull.empty() && hull.back().first == x) continue;  // same robot time: keep the lowest host time
    while (hull.size() >= 2) {
      const auto& [x1, y1] = hull[hull.size() - 2];
      const auto& [x2, y2] = hull[hull.size() - 1];
      if ((x2 - x1) * (y - y1) - (y2 - y1) * (x - x1) <= 0.0)
        hull.pop_back();  // x2 lies on or above the chord: not on the lower hull
      else
        break;
    }
    hull.emplace_back(x, y);
  }
  std::size_t k = 0;
  while (k + 2 < hull.size() && hull[k + 1].first < mean_r) ++k;
  const auto [xa, ya] = hull[k];
  const auto [xb, yb] = hull[k + 1];
  const double slope = (yb - ya) / (xb - xa);
  ClockFit fit;
  fit.skew = slope - 1.0;
  fit.reference_robot_s = r0 + xa;
  fit.reference_host_s = h0 + ya;
  fit.offset_s = fit.HostTime(0.0);
  fit.pairs = p.size();
  fit.hull_points = hull.size();
  std::vector<double> delays;
  delays.reserve(p.size());
  for (const auto& q : p) delays.push_back(std::max(0.0, q.host_time_s - fit.HostTime(q.robot_time_s)));
  fit.max_delay_s = *std::max_element(delays.begin(), delays.end());
  std::nth_element(delays.begin(), delays.begin() + static_cast<long>(delays.size() / 2), delays.end());
  fit.median_delay_s = delays[delays.size() / 2];
  return fit;
}

std::optional<LatencyEstimate> EstimateLag(const std::vector<double>& t_a_s, const std::vector<double>& a,
                                           const std::vector<double>& t_b_s, const std::vector<double>& b,
                                           const LatencyConfig& config, std::string* why) {
  if (t_a_s.size() != a.size() || t_b_s.size() != b.size() || a.size() < 3 || b.size() < 3) {
    Say(why, "latency: each signal needs at least 3 samples");
    return std::nullopt;
  }
  const double t0 = std::max(t_a_s.front(), t_b_s.front()), t1 = std::min(t_a_s.back(), t_b_s.back());
  if (t1 - t0 < config.min_overlap_s) {
    Say(why, "latency: the signals overlap for " + std::to_string(std::max(0.0, t1 - t0)) + " s, need " +
                 std::to_string(config.min_overlap_s) + " s");
    return std::nullopt;
  }
  const double dt = config.grid_period_s;
  const auto count = static_cast<std::size_t>(std::floor((t1 - t0) / dt)) + 1;
  const auto ga = Resample(t_a_s, a, t0, dt, count), gb = Resample(t_b_s, b, t0, dt, count);
  const long max_lag = std::max(1L, static_cast<long>(std::lround(config.max_lag_s / dt)));
  std::vector<double> c(static_cast<std::size_t>(2 * max_lag + 1));
  for (long lag = -max_lag; lag <= max_lag; ++lag)
    c[static_cast<std::size_t>(lag + max_lag)] = CorrelationAtLag(ga, gb, lag);
  const auto best = static_cast<long>(std::max_element(c.begin(), c.end()) - c.begin());
  const double peak = c[static_cast<std::size_t>(best)];
  if (peak < config.min_correlation) {
    Say(why, "latency: correlation peak " + std::to_string(peak) + " below " + std::to_string(config.min_correlation) +
                 " (too little common motion)");
    return std::nullopt;
  }
  if (best == 0 || best == 2 * max_lag) {
    Say(why, "latency: the correlation peak is at the edge of the +-" + std::to_string(config.max_lag_s) +
                 " s search range");
    return std::nullopt;
  }
  // Parabola through (-1, c-), (0, c0), (+1, c+): vertex at (c- - c+) / (2 (c- - 2 c0 + c+)).
  const double cm = c[static_cast<std::size_t>(best - 1)], cp = c[static_cast<std::size_t>(best + 1)];
  const double den = cm - 2.0 * peak + cp;
  const double delta = den < 0.0 ? std::clamp(0.5 * (cm - cp) / den, -0.5, 0.5) : 0.0;
  LatencyEstimate est;
  est.lag_s = (static_cast<double>(best - max_lag) + delta) * dt;
  est.peak_correlation = peak;
  est.grid_period_s = dt;
  est.samples = count;
  return est;
}

std::vector<TimedSample> InRobotTimeOrder(std::vector<TimedSample> samples) {
  std::stable_sort(samples.begin(), samples.end(), [](const TimedSample& a, const TimedSample& b) {
    return a.sample.robot_time_us < b.sample.robot_time_us;
  });
  samples.erase(std::unique(samples.begin(), samples.end(),
                            [](const TimedSample& a, const TimedSample& b) {
                              return a.sample.robot_time_us == b.sample.robot_time_us;
                            }),
                samples.end());
  return samples;
}

std::vector<ClockPair> ClockPairs(const std::vector<TimedSample>& samples) {
  std::vector<ClockPair> pairs;
  pairs.reserve(samples.size());
  for (const auto& r : samples) pairs.push_back({static_cast<double>(r.sample.robot_time_us) * 1e-6, r.host_time_s});
  return pairs;
}

}  // namespace navcal::core
