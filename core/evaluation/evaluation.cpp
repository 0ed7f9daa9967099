#include "core/evaluation/evaluation.hpp"

#include <algorithm>
#include <cmath>

#include "core/base/error.hpp"
#include "core/evaluation/motion_plane.hpp"
#include "core/evaluation/odometry_position_calibration.hpp"

namespace navcal::core {

namespace {

/// Linear interpolation of a sampled series at t (clamped to the ends).
double Interpolate(const std::vector<double>& t, const std::vector<double>& v, double ti) {
  if (ti <= t.front()) return v.front();
  if (ti >= t.back()) return v.back();
  const auto it = std::upper_bound(t.begin(), t.end(), ti);
  const auto j = static_cast<std::size_t>(it - t.begin());
  const double u = (ti - t[j - 1]) / (t[j] - t[j - 1]);
  return v[j - 1] + u * (v[j] - v[j - 1]);
}

/// Cubic Hermite interpolation at ti (clamped to the ends), the slope at each sample that of the
/// parabola through it and its neighbours: exact for a constant acceleration. A chord is not:
/// it runs ahead of a speeding-up position and behind a slowing-down one by a dt^2 / 8 over a
/// gap dt, so a speed taken from chords starts and stops early, by more the sparser the samples
/// (measured on quick.yaml with 30 % telemetry loss, the grid lag refined: the lag moved by
/// +0.28 ms on average with chords, +0.27 ms with these; less on seeds 1-3, more on 4-5).
double InterpolateCubic(const std::vector<double>& t, const std::vector<double>& v, double ti) {
  if (t.size() < 3) return Interpolate(t, v, ti);
  if (ti <= t.front()) return v.front();
  if (ti >= t.back()) return v.back();
  const auto j = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), ti) - t.begin());
  const auto slope = [&](std::size_t k) {
    const std::size_t a = std::min(k == 0 ? 0 : k - 1, t.size() - 3), b = a + 1, c = a + 2;
    const double h0 = t[b] - t[a], h1 = t[c] - t[b];
    const double d0 = (v[b] - v[a]) / h0, d1 = (v[c] - v[b]) / h1;
    // Derivative at t[k] of the parabola through a, b, c.
    if (k == a) return d0 - h0 * (d1 - d0) / (h0 + h1);
    if (k == b) return (h1 * d0 + h0 * d1) / (h0 + h1);
    return d1 + h1 * (d1 - d0) / (h0 + h1);
  };
  const double h = t[j] - t[j - 1], u = (ti - t[j - 1]) / h;
  const double m0 = slope(j - 1) * h, m1 = slope(j) * h;
  const double u2 = u * u, u3 = u2 * u;
  return (2 * u3 - 3 * u2 + 1) * v[j - 1] + (u3 - 2 * u2 + u) * m0 + (-2 * u3 + 3 * u2) * v[j] + (u3 - u2) * m1;
}

/// Central-difference derivative over +-half_s (shortened at the ends): a symmetric window adds
/// no delay, which matters because these rates are cross-correlated to find the latency.
std::vector<double> Rates(const std::vector<double>& t, const std::vector<double>& v, double half_s) {
  std::vector<double> r(t.size(), 0.0);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double h = std::min({half_s, t[i] - t.front(), t.back() - t[i]});
    if (h <= 0.0) continue;
    r[i] = (InterpolateCubic(t, v, t[i] + h) - InterpolateCubic(t, v, t[i] - h)) / (2.0 * h);
  }
  // The end samples take their neighbour's rate.
  if (t.size() >= 2) r.front() = r[1], r.back() = r[t.size() - 2];
  return r;
}

std::vector<double> Unwrap(const std::vector<double>& angles) {
  std::vector<double> u(angles.size());
  for (std::size_t i = 0; i < angles.size(); ++i)
    u[i] = i == 0 ? angles[0] : u[i - 1] + WrapAngle(angles[i] - angles[i - 1]);
  return u;
}

/// Speed |dp/dt| by central differences.
std::vector<double> Speeds(const std::vector<double>& t, const std::vector<double>& x, const std::vector<double>& y,
                           double half_s) {
  const auto vx = Rates(t, x, half_s), vy = Rates(t, y, half_s);
  std::vector<double> v(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) v[i] = std::hypot(vx[i], vy[i]);
  return v;
}

/// An estimate as time series (times already on the reference clock before latency).
struct Series {
  std::vector<double> t;
  std::vector<Pose2> pose;
  bool has_heading = false;
  std::vector<double> gyro;  ///< rad/s, empty when there is none
};

void Components(const std::vector<Pose2>& poses, std::vector<double>& x, std::vector<double>& y,
                std::vector<double>& h) {
  x.clear(), y.clear(), h.clear();
  for (const auto& p : poses) x.push_back(p.x_m), y.push_back(p.y_m), h.push_back(p.theta_rad);
}

/// Two timed signals cross-correlated for the latency.
struct Signals {
  std::vector<double> ta, a, tb, b;
};

/// The samples of (t, v) with t in [lo, hi].
void Slice(const std::vector<double>& t, const std::vector<double>& v, double lo, double hi, std::vector<double>& ts,
           std::vector<double>& vs) {
  const auto a = static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), lo) - t.begin());
  const auto b = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), hi) - t.begin());
  ts.assign(t.begin() + static_cast<long>(a), t.begin() + static_cast<long>(b));
  vs.assign(v.begin() + static_cast<long>(a), v.begin() + static_cast<long>(b));
}

/// Standard error of the lag: the spread of lags estimated on up to 4 disjoint blocks of the
/// overlap (each at least min_overlap_s long), divided by sqrt(blocks). Errors of blocks this
/// long are nearly independent, which is what the division assumes. nullopt below 2 blocks.
std::optional<double> BlockLagStd(const Signals& s, const LatencyConfig& config) {
  if (s.ta.empty() || s.tb.empty()) return std::nullopt;
  const double lo = std::max(s.ta.front(), s.tb.front()), hi = std::min(s.ta.back(), s.tb.back());
  constexpr int kMaxBlocks = 4;
  const int blocks = hi > lo ? std::min(kMaxBlocks, static_cast<int>((hi - lo) / config.min_overlap_s)) : 0;
  if (blocks < 2) return std::nullopt;
  const double width = (hi - lo) / blocks;
  std::vector<double> lags;
  for (int k = 0; k < blocks; ++k) {
    const double b0 = lo + k * width, b1 = b0 + width;
    Signals part;
    Slice(s.ta, s.a, b0 - config.max_lag_s, b1 + config.max_lag_s, part.ta, part.a);
    Slice(s.tb, s.b, b0, b1, part.tb, part.b);
    if (part.ta.size() < 3 || part.tb.size() < 3) continue;
    if (const auto lag = EstimateLag(part.ta, part.a, part.tb, part.b, config)) lags.push_back(lag->lag_s);
  }
  if (lags.size() < 2) return std::nullopt;
  double mean = 0.0, var = 0.0;
  for (const double l : lags) mean += l;
  mean /= static_cast<double>(lags.size());
  for (const double l : lags) var += (l - mean) * (l - mean);
  var /= static_cast<double>(lags.size() - 1);
  return std::sqrt(var / static_cast<double>(lags.size()));
}

/// One signal's lag with its standard error (nullopt: fewer than 2 blocks).
struct LagCandidate {
  std::string signal;
  LatencyEstimate estimate;
  std::optional<double> std_s;
};

/// Applies the candidate's lag unless it is within `latency_significance` standard errors of 0.
void Apply(const LagCandidate& c, const EvaluationConfig& config, SyncResult& sync) {
  sync.latency = c.estimate;
  sync.latency_signal = c.signal;
  sync.latency_std_s = c.std_s;
  const double lag = c.estimate.lag_s;
  if (c.std_s && std::abs(lag) <= config.latency_significance * *c.std_s) {
    sync.latency_note = "latency " + std::to_string(lag) + " s +- " + std::to_string(*c.std_s) + " s is within " +
                        std::to_string(config.latency_significance) + " standard errors of 0: not applied";
    return;
  }
  sync.time_offset_s = -lag;
  sync.latency_applied = true;
  if (!c.std_s)
    sync.latency_note = "latency uncertainty unknown (fewer than 2 blocks of " +
                        std::to_string(config.latency.min_overlap_s) + " s): applied";
}

/// Lag of the estimate behind the reference, from the speed profiles and from the heading rates
/// (gyro or odometry heading against the reference heading). Of two candidates the one with the
/// smaller standard error (independent blocks) is applied; without standard errors, the heading
/// rate (sharper in time) unless the two disagree by more than kLatencyAgreementS and speed
/// correlates better. A heading derived from the motion of one LED (`heading_measured` false) is
/// biased where the LED sits off the axle: its course turns by atan(offset * rate / speed) at
/// once as a turn begins and ends, ahead of the body (on quick.yaml's corners by ~12 ms). So when
/// such a heading-rate lag and the speed lag disagree by more than kLatencyConsistency combined
/// standard errors, the speed lag is applied.
void EstimateLatency(const Trajectory& reference, bool heading_measured, const Series& est,
                     const EvaluationConfig& config, SyncResult& sync) {
  if (config.latency_mode == LatencyMode::kFixed) {
    sync.time_offset_s = 0.0 - config.latency_s;  // +0 for 0, not -0
    sync.latency_applied = true;
    if (sync.latency_note.empty())
      sync.latency_note = "latency not estimated: " + std::to_string(config.latency_s) + " s applied as configured";
    return;
  }
  std::vector<double> rt, rx, ry, rh;
  for (const auto& p : reference.poses())
    rt.push_back(p.t_s), rx.push_back(p.x_m), ry.push_back(p.y_m), rh.push_back(p.theta_rad);
  std::vector<double> ex, ey, eh;
  Components(est.pose, ex, ey, eh);
  const double w = config.rate_half_window_s;
  std::string why_heading;
  std::optional<LagCandidate> by_heading;
  const bool gyro =
      !est.gyro.empty() && std::any_of(est.gyro.begin(), est.gyro.end(), [](double g) { return g != 0.0; });
  if (reference.has_heading() && (gyro || est.has_heading)) {
    const Signals heading{rt, Rates(rt, Unwrap(rh), w), est.t, gyro ? est.gyro : Rates(est.t, Unwrap(eh), w)};
    if (const auto lag = EstimateLag(heading.ta, heading.a, heading.tb, heading.b, config.latency, &why_heading))
      by_heading = LagCandidate{gyro ? "gyro_rate" : "heading_rate", *lag, BlockLagStd(heading, config.latency)};
  }
  constexpr double kLatencyAgreementS = 0.02;
  std::string why_speed;
  const Signals speed{rt, Speeds(rt, rx, ry, w), est.t, Speeds(est.t, ex, ey, w)};
  std::optional<LagCandidate> by_speed;
  if (const auto lag = EstimateLag(speed.ta, speed.a, speed.tb, speed.b, config.latency, &why_speed))
    by_speed = LagCandidate{"speed", *lag, BlockLagStd(speed, config.latency)};
  constexpr double kLatencyConsistency = 3.0;
  if (by_heading && by_speed && !heading_measured && by_heading->std_s && by_speed->std_s &&
      std::abs(by_heading->estimate.lag_s - by_speed->estimate.lag_s) >
          kLatencyConsistency * std::hypot(*by_heading->std_s, *by_speed->std_s)) {
    Apply(*by_speed, config, sync);
    sync.latency_note += std::string(sync.latency_note.empty() ? "" : "; ") + "heading-rate lag " +
                         std::to_string(by_heading->estimate.lag_s) +
                         " s disagrees with the speed lag (heading from the motion of one marker): speed applied";
  } else if (by_heading && by_speed) {
    const bool heading_better =
        by_heading->std_s && by_speed->std_s
            ? *by_heading->std_s <= *by_speed->std_s
            : std::abs(by_heading->estimate.lag_s - by_speed->estimate.lag_s) <= kLatencyAgreementS ||
                  by_heading->estimate.peak_correlation >= by_speed->estimate.peak_correlation;
    Apply(heading_better ? *by_heading : *by_speed, config, sync);
  } else if (by_heading || by_speed) {
    Apply(by_heading ? *by_heading : *by_speed, config, sync);
  } else {
    sync.latency_note = (why_heading.empty() ? "" : why_heading + "; ") + why_speed + "; no latency applied";
  }
}

/// Paired samples of one estimate against the reference.
struct Pairing {
  std::vector<std::size_t> index;  ///< into the estimate series
  std::vector<double> t;
  std::vector<Pose2> reference;
  std::vector<Eigen::Vector2d> reference_position;
  std::vector<double> reference_heading;  ///< empty without any heading
};

Pairing Pair(const Trajectory& reference, const Series& est, double max_gap_s) {
  Pairing p;
  for (std::size_t i = 0; i < est.t.size(); ++i) {
    const auto pose = reference.PoseAt(est.t[i], max_gap_s);
    if (!pose) continue;
    p.index.push_back(i);
    p.t.push_back(est.t[i]);
    p.reference.push_back(*pose);
    p.reference_position.emplace_back(pose->x_m, pose->y_m);
    if (reference.has_heading()) p.reference_heading.push_back(pose->theta_rad);
  }
  return p;
}

struct Measured {
  std::optional<Alignment> alignment;
  std::string note;
  std::optional<Alignment> whole_path;
  DriftResult drift;
  std::vector<Pose2> aligned;
};

/// Standard error of the drift slope that comes from the initial-segment alignment: a delete-a-
/// block jackknife over kJackknifeBlocks contiguous blocks of the fitted pairs (contiguous, so
/// that errors correlated along the path, like a smooth floor-model error, count). The fit's
/// heading error grows into the errors of the whole run, so on a drive of a few metres this is
/// the largest term of the interval. nullopt for other alignments or too few pairs.
std::optional<double> AlignmentRateStd(const Pairing& pairing, const std::vector<Pose2>& est, const Alignment& fitted,
                                       const DriftResult& drift, const AlignmentConfig& config) {
  constexpr std::size_t kJackknifeBlocks = 5;
  const std::size_t n = fitted.points;
  if (fitted.method != AlignmentMethod::kInitialSegment || n < 4 * kJackknifeBlocks || !drift.rate) {
    return std::nullopt;
  }
  std::vector<double> s;
  for (const auto& e : drift.errors) s.push_back(e.s_m);
  std::vector<double> rates;
  for (std::size_t k = 0; k < kJackknifeBlocks; ++k) {
    const std::size_t lo = k * n / kJackknifeBlocks, hi = (k + 1) * n / kJackknifeBlocks;
    std::vector<Eigen::Vector2d> a, b;
    for (std::size_t i = 0; i < n; ++i) {
      if (i >= lo && i < hi) continue;
      a.emplace_back(est[i].x_m, est[i].y_m);
      b.push_back(pairing.reference_position[i]);
    }
    const auto fit = FitRigid2D(a, b, config.min_extent_m);
    if (!fit) return std::nullopt;
    std::vector<double> e;
    for (std::size_t i = 0; i < s.size(); ++i) {
      const Pose2 p = *fit * est[i];
      e.push_back(std::hypot(p.x_m - pairing.reference[i].x_m, p.y_m - pairing.reference[i].y_m));
    }
    rates.push_back(SlopeThroughOrigin(s, e));
  }
  double mean = 0.0, var = 0.0;
  for (const double r : rates) mean += r;
  mean /= static_cast<double>(rates.size());
  for (const double r : rates) var += (r - mean) * (r - mean);
  const double k = static_cast<double>(rates.size());
  return std::sqrt((k - 1.0) / k * var);
}

/// Aligns estimate poses (paired) and measures the drift. Headings count only if both carry one.
Measured AlignAndMeasure(const Pairing& pairing, const std::vector<Pose2>& est, bool headings,
                         const EvaluationConfig& config) {
  Measured m;
  m.alignment =
      AlignOdometry(pairing.t, est, pairing.reference_position, pairing.reference_heading, config.alignment, &m.note);
  AlignmentConfig whole = config.alignment;
  whole.method = AlignmentMethod::kWholePath;
  m.whole_path = AlignOdometry(pairing.t, est, pairing.reference_position, pairing.reference_heading, whole);
  if (!m.alignment) {
    m.drift.rate_note = m.note;
    return m;
  }
  for (const auto& p : est) m.aligned.push_back(m.alignment->floor_from_odom * p);
  m.drift = EvaluateDrift(pairing.t, pairing.reference, m.aligned, headings, config.drift);
  m.drift.rate_alignment_std = AlignmentRateStd(pairing, est, *m.alignment, m.drift, config.alignment);
  if (m.drift.rate_alignment_std) WidenRateInterval(m.drift, *m.drift.rate_alignment_std);
  return m;
}

/// Standard error of the drift slope that comes from the time offset: half the difference of the
/// slopes with the offset moved by -std and +std (`est` carries the applied offset). nullopt
/// when either cannot be measured.
std::optional<double> OffsetRateStd(const Trajectory& ref, const Series& est, double std_s, bool headings,
                                    const EvaluationConfig& config) {
  double rates[2];
  for (int side = 0; side < 2; ++side) {
    Series shifted = est;
    for (auto& t : shifted.t) t += side == 0 ? -std_s : std_s;
    const Pairing pairing = Pair(ref, shifted, config.max_gap_s);
    std::vector<Pose2> poses;
    for (const auto i : pairing.index) poses.push_back(shifted.pose[i]);
    const auto rate = AlignAndMeasure(pairing, poses, headings, config).drift.rate;
    if (!rate) return std::nullopt;
    rates[side] = *rate;
  }
  return std::abs(rates[1] - rates[0]) / 2.0;
}

/// Adds the offset's share to the drift interval of `out` (after Fill).
void AddOffsetUncertainty(EvaluationResult& out, const Trajectory& ref, const Series& est, bool headings,
                          const EvaluationConfig& config) {
  if (!out.sync.latency_applied || !out.sync.latency_std_s || !out.drift.rate) return;
  out.drift.rate_offset_std = OffsetRateStd(ref, est, *out.sync.latency_std_s, headings, config);
  if (out.drift.rate_offset_std) WidenRateInterval(out.drift, *out.drift.rate_offset_std);
}

void Fill(EvaluationResult& out, const Pairing& pairing, Measured&& m) {
  out.alignment = m.alignment;
  out.alignment_note = m.note;
  out.whole_path = m.whole_path;
  out.drift = std::move(m.drift);
  out.paired_samples = pairing.t.size();
  out.paired_t_s = pairing.t;
  out.paired_reference = pairing.reference;
  out.paired_estimate = std::move(m.aligned);
}

/// Reference track prepared for comparison: smoothed, heading from motion if it has none.
Trajectory PrepareReference(const Trajectory& reference, const EvaluationConfig& config, std::string& source) {
  if (reference.size() < 2) throw InputError("reference track: fewer than 2 samples");
  Trajectory r = reference.Smoothed(config.reference_smoothing_s);
  source = r.has_heading() ? "reference" : "motion";
  if (!r.has_heading()) r = r.WithMotionHeading(config.rate_half_window_s, config.motion_heading_min_speed_m_s);
  return r;
}

void GyroFigures(const Series& est, const Pairing& pairing, const std::vector<EncoderSample>& enc,
                 const Trajectory& reference, bool true_heading, const DriftResult& drift,
                 const EvaluationConfig& config, GyroResult& g) {
  if (est.gyro.empty()) {
    g.note = "no gyro data";
    return;
  }
  // Longest run without encoder motion.
  std::size_t best_lo = 0, best_hi = 0, lo = 0;
  for (std::size_t i = 1; i <= enc.size(); ++i) {
    const bool moved = i == enc.size() || enc[i].left != enc[i - 1].left || enc[i].right != enc[i - 1].right;
    if (moved) {
      if (i - 1 > lo && est.t[i - 1] - est.t[lo] > est.t[best_hi] - est.t[best_lo]) best_lo = lo, best_hi = i - 1;
      lo = i;
    }
  }
  const double static_s = est.t[best_hi] - est.t[best_lo];
  g.static_duration_s = static_s;
  if (static_s >= config.min_static_s && best_hi - best_lo >= 10) {
    const std::vector<double> w(est.gyro.begin() + static_cast<long>(best_lo),
                                est.gyro.begin() + static_cast<long>(best_hi) + 1);
    double sum = 0.0;
    for (const double x : w) sum += x;
    g.bias_rad_s = sum / static_cast<double>(w.size());
    g.bias_source = "static_segment";
    g.allan = AllanDeviation(w, static_s / static_cast<double>(w.size() - 1));
    g.noise = GyroNoiseFromAllan(g.allan);
  } else {
    g.note = "no static segment of " + std::to_string(config.min_static_s) + " s: no Allan deviation";
  }
  if (!true_heading || pairing.t.size() < 3) {
    g.note += std::string(g.note.empty() ? "" : "; ") + "reference has no measured heading: no gyro heading drift";
    return;
  }
  const auto ref_heading = Unwrap(pairing.reference_heading);
  std::vector<double> rt, rh;
  for (const auto& p : reference.poses()) rt.push_back(p.t_s), rh.push_back(p.theta_rad);
  const auto ref_rate_full = Rates(rt, Unwrap(rh), config.rate_half_window_s);
  if (!g.bias_rad_s) {
    double sum = 0.0;
    for (std::size_t k = 0; k < pairing.t.size(); ++k)
      sum += est.gyro[pairing.index[k]] - Interpolate(rt, ref_rate_full, pairing.t[k]);
    g.bias_rad_s = sum / static_cast<double>(pairing.t.size());
    g.bias_source = "reference_heading_rate";
  }
  // Integrated gyro heading (trapezoid) minus the reference heading change, vs time and distance.
  std::vector<double> dt, ds, err;
  double integrated = 0.0;
  for (std::size_t k = 0; k < pairing.t.size(); ++k) {
    if (k > 0)
      integrated +=
          0.5 * (est.gyro[pairing.index[k]] + est.gyro[pairing.index[k - 1]]) * (pairing.t[k] - pairing.t[k - 1]);
    dt.push_back(pairing.t[k] - pairing.t[0]);
    ds.push_back(k < drift.errors.size() ? drift.errors[k].s_m : 0.0);
    err.push_back(integrated - (ref_heading[k] - ref_heading[0]));
  }
  g.heading_drift_rad_per_s = SlopeThroughOrigin(dt, err);
  if (drift.distance_m > 0.0) g.heading_drift_rad_per_m = SlopeThroughOrigin(ds, err);
  g.final_heading_error_rad = err.back();
}

}  // namespace

namespace {

/// Share of the estimate's time stamps that are also reference time stamps (to 1 us) for the
/// estimate to count as frame-synchronous with the reference.
constexpr double kSharedStampShare = 0.9;
constexpr double kSharedStampToleranceS = 1e-6;

bool ShareTimestamps(const PoseTrack& reference, const PoseTrack& estimate) {
  std::size_t shared = 0;
  std::size_t j = 0;
  const auto& r = reference.poses;
  for (const auto& e : estimate.poses) {
    while (j + 1 < r.size() && r[j].t_s < e.t_s - kSharedStampToleranceS) ++j;
    if (std::abs(r[j].t_s - e.t_s) <= kSharedStampToleranceS) ++shared;
  }
  return static_cast<double>(shared) >= kSharedStampShare * static_cast<double>(estimate.size());
}

Eigen::Isometry3d Isometry(const TimedPose3& p) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() = p.orientation.toRotationMatrix();
  x.translation() = p.position_m;
  return x;
}

/// The planar evaluation; `reference3` / `estimate3` are the same tracks as 3-D poses in the
/// evaluation's frame (for the KITTI segments).
EvaluationResult EvaluatePlanar(const Trajectory& reference, const Trajectory& estimate, const PoseTrack& reference3,
                                const PoseTrack& estimate3, const EvaluationConfig& config) {
  config.Validate();
  EvaluationResult out;
  const bool true_heading = reference.has_heading();
  const Trajectory ref = PrepareReference(reference, config, out.heading_source);
  if (estimate.size() < 2) throw InputError("estimate: fewer than 2 samples");
  Series est;
  for (const auto& p : estimate.poses()) est.t.push_back(p.t_s), est.pose.push_back(p.pose());
  est.has_heading = estimate.has_heading();
  out.reference_samples = reference.size();
  out.estimate_samples = estimate.size();
  out.sync.clock_note = "no robot clock: trajectories are compared on their own time stamps";
  EstimateLatency(ref, out.heading_source == "reference", est, config, out.sync);
  for (auto& t : est.t) t += out.sync.time_offset_s;
  const Pairing pairing = Pair(ref, est, config.max_gap_s);
  if (pairing.t.size() < 2)
    throw InputError("estimate and reference do not overlap in time (after an offset of " +
                     std::to_string(out.sync.time_offset_s) + " s)");
  std::vector<Pose2> poses;
  for (const auto i : pairing.index) poses.push_back(est.pose[i]);
  Fill(out, pairing, AlignAndMeasure(pairing, poses, true_heading && est.has_heading, config));
  AddOffsetUncertainty(out, ref, est, true_heading && est.has_heading, config);
  if (config.drift.segment_definition == SegmentDefinition::kKitti) {
    if (!reference3.has_orientation || !estimate3.has_orientation)
      throw InputError("--segments kitti needs orientations in both trajectories (" +
                       (reference3.has_orientation ? estimate3.source : reference3.source) + " has none)");
    std::vector<Eigen::Isometry3d> r3, e3;
    for (std::size_t k = 0; k < pairing.t.size(); ++k) {
      const auto rp = InterpolatePose(reference3, pairing.t[k]);
      const auto ep = InterpolatePose(estimate3, pairing.t[k] - out.sync.time_offset_s);
      if (!rp || !ep) continue;
      r3.push_back(Isometry(*rp));
      e3.push_back(Isometry(*ep));
    }
    out.drift.segments = KittiSegmentErrors(r3, e3, out.drift.segments_summary);
  }
  out.odometry.note = "no encoder data";
  out.gyro.note = "no gyro data";
  return out;
}

/// A track mapped by `b_from_a` and expressed in `plane` coordinates.
PoseTrack InPlane(const PoseTrack& track, const MotionPlane& plane, const Similarity3& b_from_a) {
  PoseTrack out = track;
  const Eigen::Quaterniond plane_from_world(plane.world_from_plane.transpose());
  const Eigen::Quaterniond rotation(b_from_a.rotation);
  for (auto& p : out.poses) {
    p.position_m = plane.ToPlane(b_from_a(p.position_m));
    p.orientation = (plane_from_world * rotation * p.orientation).normalized();
  }
  return out;
}

}  // namespace

void EvaluationConfig::Validate() const {
  const auto check = [](const char* field, double value, double lo) {
    if (!(value >= lo) || !std::isfinite(value))
      throw InputError(std::string("evaluation ") + field + ": " + std::to_string(value) + " is out of range");
  };
  check("reference_smoothing_s", reference_smoothing_s, 0.0);
  check("max_gap_s", max_gap_s, 0.0);
  check("latency_s", latency_s, -1e6);
  check("latency_significance", latency_significance, 0.0);
  check("max_out_of_plane_share", max_out_of_plane_share, 0.0);
  check("rate_half_window_s", rate_half_window_s, 0.0);
  check("motion_heading_min_speed_m_s", motion_heading_min_speed_m_s, 0.0);
  check("min_static_s", min_static_s, 0.0);
  // LatencyConfig lives with the cross-correlation (clock_sync.hpp); its fields are checked here.
  check("latency.grid_period_s", latency.grid_period_s, 1e-6);
  check("latency.max_lag_s", latency.max_lag_s, 0.0);
  check("latency.min_overlap_s", latency.min_overlap_s, 1e-6);
  check("latency.min_correlation", latency.min_correlation, -1.0);
  alignment.Validate();
  drift.Validate();
  odometry_calibration.Validate();
}

EvaluationResult EvaluateTrajectories(const Trajectory& reference, const Trajectory& estimate,
                                      const EvaluationConfig& config) {
  return EvaluatePlanar(reference, estimate, ToPoseTrack(reference), ToPoseTrack(estimate), config);
}

EvaluationResult EvaluateTrajectories(const PoseTrack& reference, const PoseTrack& estimate,
                                      const EvaluationConfig& config) {
  config.Validate();
  EvaluationConfig c = config;
  std::string latency_note;
  if (c.latency_mode == LatencyMode::kDefault) {
    if (ShareTimestamps(reference, estimate)) {
      c.latency_mode = LatencyMode::kFixed;
      c.latency_s = 0.0;
      latency_note =
          "both inputs share their time stamps (frame-synchronous): latency 0 (--latency-s auto estimates it)";
    } else {
      c.latency_mode = LatencyMode::kAuto;
    }
  }
  PlaneResult plane;
  PoseTrack ref3 = reference, est3 = estimate;
  if (reference.IsPlanarXY() && estimate.IsPlanarXY() && !c.alignment.with_scale) {
    plane.note = "both inputs are planar in x-y: evaluated in x-y";
  } else {
    std::string why;
    std::vector<Eigen::Vector3d> points;
    for (const auto& p : reference.poses) points.push_back(p.position_m);
    const auto fitted = FitMotionPlane(points, &why);
    if (!fitted) throw InputError(reference.source + ": " + why);
    plane.fitted = true;
    plane.normal = fitted->normal();
    plane.out_of_plane_rms_m = fitted->out_of_plane_rms_m;
    plane.in_plane_extent_m = fitted->in_plane_extent_m;
    const double share = fitted->out_of_plane_rms_m / std::max(fitted->in_plane_extent_m, 1e-12);
    const std::string figures = "out-of-plane RMS " + std::to_string(fitted->out_of_plane_rms_m * 1e3) + " mm is " +
                                std::to_string(100.0 * share) + "% of the in-plane extent " +
                                std::to_string(fitted->in_plane_extent_m * 1e3) + " mm (limit " +
                                std::to_string(100.0 * c.max_out_of_plane_share) + "%)";
    if (share > c.max_out_of_plane_share && !c.allow_3d)
      throw InputError(reference.source + ": the motion is not planar: " + figures +
                       "; --allow-3d evaluates its in-plane part");
    // The 3-D alignment pairs at the configured latency (0 when estimated: a few milliseconds of
    // lag barely move a whole-path fit); the planar evaluation then estimates the latency.
    const double offset = c.latency_mode == LatencyMode::kFixed ? -c.latency_s : 0.0;
    std::vector<Eigen::Vector3d> a, b;
    for (const auto& e : estimate.poses)
      if (const auto r = InterpolatePose(reference, e.t_s + offset, c.max_gap_s))
        a.push_back(e.position_m), b.push_back(r->position_m);
    const auto sim = FitSimilarity3D(a, b, c.alignment.with_scale, c.alignment.min_extent_m);
    if (!sim)
      throw InputError(estimate.source +
                       ": fewer than 3 samples overlap the reference in time, or they span less than " +
                       std::to_string(c.alignment.min_extent_m) + " m: no 3-D alignment");
    if (c.alignment.with_scale) plane.scale = sim->scale;
    plane.alignment_rms_m = sim->rms_m;
    ref3 = InPlane(reference, *fitted, Similarity3{});
    est3 = InPlane(estimate, *fitted, *sim);
    plane.note = std::string("plane fitted to the reference; estimate aligned in 3-D (") +
                 (c.alignment.with_scale ? "with scale" : "rigid") + ") and both evaluated in it";
    if (share > c.max_out_of_plane_share)
      plane.note += "; --allow-3d: the motion is not planar (" + figures + "), only its in-plane part is evaluated";
  }
  EvaluationResult out = EvaluatePlanar(PlanarTrajectory(ref3), PlanarTrajectory(est3), ref3, est3, c);
  if (!latency_note.empty()) out.sync.latency_note = latency_note;
  out.plane = plane;
  out.duplicates_dropped = reference.duplicates_dropped + estimate.duplicates_dropped;
  return out;
}

EvaluationResult EvaluateRecording(const Trajectory& reference, const std::vector<TelemetryRecord>& telemetry,
                                   const EvaluationConfig& config) {
  config.Validate();
  EvaluationResult out;
  const bool true_heading = reference.has_heading();
  const Trajectory ref = PrepareReference(reference, config, out.heading_source);
  out.reference_samples = reference.size();
  out.estimate_samples = telemetry.size();

  // Robot clock order, duplicates (same robot time) dropped.
  const std::vector<TelemetryRecord> tel = InRobotTimeOrder(telemetry);
  if (tel.size() < 2) throw InputError("telemetry: fewer than 2 samples with distinct robot times");
  out.sync.clock = FitClockLowerHull(ClockPairs(tel), &out.sync.clock_note);

  Series est;
  std::vector<EncoderSample> enc;
  for (const auto& r : tel) {
    const auto& s = r.sample;
    const double robot_s = static_cast<double>(s.robot_time_us) * 1e-6;
    est.t.push_back(out.sync.clock ? out.sync.clock->HostTime(robot_s) : r.host_time_s);
    est.pose.push_back({static_cast<double>(s.x_um) * 1e-6, static_cast<double>(s.y_um) * 1e-6,
                        WrapAngle(static_cast<double>(s.theta_urad) * 1e-6)});
    est.gyro.push_back(static_cast<double>(s.gyro_z_urad_s) * 1e-6);
    enc.push_back({0.0, s.enc_left, s.enc_right});
  }
  est.has_heading = true;
  if (!out.sync.clock) {
    // Host receive times may repeat or run backwards: keep the strictly increasing ones.
    for (std::size_t i = 1; i < est.t.size(); ++i) est.t[i] = std::max(est.t[i], est.t[i - 1] + 1e-9);
  }
  EstimateLatency(ref, out.heading_source == "reference", est, config, out.sync);
  for (std::size_t i = 0; i < est.t.size(); ++i) {
    est.t[i] += out.sync.time_offset_s;
    enc[i].t_s = est.t[i];
  }

  const Pairing pairing = Pair(ref, est, config.max_gap_s);
  if (pairing.t.size() < 2)
    throw InputError("telemetry and camera track do not overlap in time (after clock sync and an offset of " +
                     std::to_string(out.sync.time_offset_s) + " s)");
  std::vector<Pose2> odom;
  std::vector<EncoderSample> paired_enc;
  for (const auto i : pairing.index) odom.push_back(est.pose[i]), paired_enc.push_back(enc[i]);
  Fill(out, pairing, AlignAndMeasure(pairing, odom, true_heading, config));
  AddOffsetUncertainty(out, ref, est, true_heading, config);

  // Odometry calibration: the linear two-step fit when the reference measures a heading; with
  // one marker the position-only fit (a heading derived from motion is noise in a spin).
  out.odometry.calibration = true_heading
                                 ? CalibrateOdometry(paired_enc, pairing.reference_position, pairing.reference_heading,
                                                     config.nominal_odometry, config.odometry_calibration)
                                 : CalibrateOdometryFromPositions(paired_enc, pairing.reference_position,
                                                                  config.nominal_odometry, config.odometry_calibration);
  auto before = AlignAndMeasure(pairing, IntegrateEncoders(paired_enc, config.nominal_odometry), true_heading, config);
  if (before.alignment) out.odometry.before = std::move(before.drift);
  if (const auto& fitted = out.odometry.calibration.calibration) {
    // The fitted marker offset is part of the calibrated model (zero for the linear fit).
    auto after = AlignAndMeasure(
        pairing, MarkerPoses(IntegrateEncoders(paired_enc, fitted->parameters), fitted->marker_offset_m), true_heading,
        config);
    if (after.alignment) out.odometry.after = std::move(after.drift);
    out.odometry.note =
        "in-sample: calibrated and evaluated on the same run; radii and track in the camera's length scale (a floor "
        "calibration scale error is not in the *_std_mm)";
  }
  if (!true_heading)
    out.odometry.note += std::string(out.odometry.note.empty() ? "" : "; ") +
                         (config.odometry_calibration.fit_marker_offset
                              ? "single marker: fitted to positions only (no heading), marker offset fitted"
                              : "single marker: fitted to positions only (no heading)");

  GyroFigures(est, pairing, enc, ref, true_heading, out.drift, config, out.gyro);
  return out;
}

std::optional<double> RemeasureDriftRate(const EvaluationResult& base, const Trajectory& reference,
                                         const EvaluationConfig& config) {
  if (reference.size() < 2 || base.paired_t_s.empty()) return std::nullopt;
  std::string source;
  const Trajectory ref = PrepareReference(reference, config, source);
  Series est;
  est.t = base.paired_t_s;
  est.pose = base.paired_estimate;
  const Pairing pairing = Pair(ref, est, config.max_gap_s);
  if (pairing.t.size() < 2) return std::nullopt;
  std::vector<Pose2> poses;
  for (const auto i : pairing.index) poses.push_back(est.pose[i]);
  // The alignment and the slope as AlignAndMeasure makes them, without its diagnostics (whole-path
  // fit, jackknife, segments, bootstrap): the same rate, at a fraction of the cost per draw.
  const auto alignment =
      AlignOdometry(pairing.t, poses, pairing.reference_position, pairing.reference_heading, config.alignment);
  if (!alignment) return std::nullopt;
  for (auto& p : poses) p = alignment->floor_from_odom * p;
  return DriftRate(pairing.reference, poses, config.drift);
}

void AddCalibrationUncertainty(EvaluationResult& result, double rate_std) {
  result.drift.rate_calibration_std = rate_std;
  WidenRateInterval(result.drift, rate_std);
}

}  // namespace navcal::core
