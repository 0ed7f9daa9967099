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
  // Below one grid step. A parabola through the grid correlations at best - 1, best, best + 1
  // is biased towards the nearest grid lag whenever the peak is not a parabola over +-1 step,
  // and speed and rate profiles with sharp starts and stops give a peak with a narrow tip; how
  // much the estimate is pulled depends on how smooth the signals are, so thinning the
  // telemetry by 30 % moved the lag on quick.yaml by +0.4 ms on average (1 ms there is 4 % of
  // the drift rate; with this and the cubic rates of evaluation.cpp, +0.3 ms: docs/reliability.md
  // "Loss, drops, latency, jitter"). So the correlation is evaluated again at fine lags around the peak,
  // with b resampled from its own samples at the shifted times (not from its grid), over one
  // fixed set of grid indices, and the peak is the vertex of a least-squares parabola over
  // +-kFitHalfWidth fine steps centred on it (recentred once): wide enough to average the tip's
  // ragged shape, centred so that a symmetric peak gives no bias.
  const long base = best - max_lag;
  const long lo = std::max(0L, 2 - base), hi = std::min(static_cast<long>(count), static_cast<long>(count) - base - 2);
  double lag_s = static_cast<double>(base) * dt;
  if (hi - lo >= 3) {
    const std::vector<double> fa(ga.begin() + lo, ga.begin() + hi);
    constexpr int kFineSteps = 20;     // per grid step: 0.5 ms on the 10 ms grid
    constexpr int kFineRange = 30;     // fine lags within +-1.5 grid steps of the grid peak
    constexpr int kFitHalfWidth = 10;  // half a grid step either side of the peak
    const double step = dt / kFineSteps;
    std::vector<double> fine(2 * kFineRange + 1);
    for (int k = -kFineRange; k <= kFineRange; ++k) {
      const double tau = lag_s + k * step;
      const auto fb =
          Resample(t_b_s, b, t0 + dt * static_cast<double>(lo) + tau, dt, static_cast<std::size_t>(hi - lo));
      fine[static_cast<std::size_t>(k + kFineRange)] = CorrelationAtLag(fa, fb, 0);
    }
    double centre = static_cast<double>(std::max_element(fine.begin(), fine.end()) - fine.begin());
    for (int pass = 0; pass < 2; ++pass) {
      const long at = std::clamp(std::lround(centre), static_cast<long>(kFitHalfWidth),
                                 static_cast<long>(2 * kFineRange - kFitHalfWidth));
      // Least squares y = p0 + p1 x + p2 x^2 over x = -W..W (symmetric: the odd sums vanish).
      double s0 = 0, s2 = 0, s4 = 0, y0 = 0, y1 = 0, y2 = 0;
      for (int x = -kFitHalfWidth; x <= kFitHalfWidth; ++x) {
        const double y = fine[static_cast<std::size_t>(at + x)], xx = x;
        s0 += 1, s2 += xx * xx, s4 += xx * xx * xx * xx, y0 += y, y1 += xx * y, y2 += xx * xx * y;
      }
      const double p1 = y1 / s2, p2 = (s0 * y2 - s2 * y0) / (s0 * s4 - s2 * s2);
      const double vertex = p2 < 0.0 ? std::clamp(-p1 / (2.0 * p2), -1.0 * kFitHalfWidth, 1.0 * kFitHalfWidth) : 0.0;
      centre = static_cast<double>(at) + vertex;
    }
    lag_s += (centre - kFineRange) * step;
  }
  LatencyEstimate est;
  est.lag_s = lag_s;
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
