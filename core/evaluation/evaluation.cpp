#include "core/evaluation/evaluation.hpp"

#include <algorithm>
#include <cmath>

#include "core/base/error.hpp"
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

/// Central-difference derivative over +-half_s (shortened at the ends): a symmetric window adds
/// no delay, which matters because these rates are cross-correlated to find the latency.
std::vector<double> Rates(const std::vector<double>& t, const std::vector<double>& v, double half_s) {
  std::vector<double> r(t.size(), 0.0);
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double h = std::min({half_s, t[i] - t.front(), t.back() - t[i]});
    if (h <= 0.0) continue;
    r[i] = (Interpolate(t, v, t[i] + h) - Interpolate(t, v, t[i] - h)) / (2.0 * h);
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

/// Lag of the estimate behind the reference; tries heading rates first, then speed.
void EstimateLatency(const Trajectory& reference, bool reference_heading, const Series& est,
                     const EvaluationConfig& config, SyncResult& sync) {
  if (!config.estimate_latency) {
    sync.time_offset_s = -config.latency_s;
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
  if (reference_heading && (!est.gyro.empty() || est.has_heading)) {
    const auto ref_rate = Rates(rt, Unwrap(rh), w);
    const bool gyro =
        !est.gyro.empty() && std::any_of(est.gyro.begin(), est.gyro.end(), [](double g) { return g != 0.0; });
    const auto est_rate = gyro ? est.gyro : Rates(est.t, Unwrap(eh), w);
    if (gyro || est.has_heading) {
      sync.latency = EstimateLag(rt, ref_rate, est.t, est_rate, config.latency, &why_heading);
      if (sync.latency) sync.latency_signal = gyro ? "gyro_rate" : "heading_rate";
    }
  }
  // Speed as a check: a heading derived from the motion of a single LED is noise while the robot
  // turns on the spot or stands, speed is not. The heading rate (sharper in time) is kept unless
  // the two disagree by more than kLatencyAgreementS and speed correlates better.
  constexpr double kLatencyAgreementS = 0.02;
  std::string why_speed;
  const auto by_speed =
      EstimateLag(rt, Speeds(rt, rx, ry, w), est.t, Speeds(est.t, ex, ey, w), config.latency, &why_speed);
  if (sync.latency && (!by_speed || std::abs(sync.latency->lag_s - by_speed->lag_s) <= kLatencyAgreementS ||
                       sync.latency->peak_correlation >= by_speed->peak_correlation)) {
    sync.time_offset_s = -sync.latency->lag_s;
    return;
  }
  sync.latency = by_speed;
  if (sync.latency) {
    sync.latency_signal = "speed";
    sync.time_offset_s = -sync.latency->lag_s;
    return;
  }
  sync.latency_note = (why_heading.empty() ? "" : why_heading + "; ") + why_speed + "; no latency applied";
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
  return m;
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

double SlopeThroughOriginOf(const std::vector<double>& x, const std::vector<double>& y) {
  return SlopeThroughOrigin(x, y);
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
  g.heading_drift_rad_per_s = SlopeThroughOriginOf(dt, err);
  if (drift.distance_m > 0.0) g.heading_drift_rad_per_m = SlopeThroughOriginOf(ds, err);
  g.final_heading_error_rad = err.back();
}

}  // namespace

EvaluationResult EvaluateTrajectories(const Trajectory& reference, const Trajectory& estimate,
                                      const EvaluationConfig& config) {
  EvaluationResult out;
  const bool true_heading = reference.has_heading();
  const Trajectory ref = PrepareReference(reference, config, out.heading_source);
  if (estimate.size() < 2) throw InputError("estimate: fewer than 2 samples");
  Series est;
  for (const auto& p : estimate.poses()) est.t.push_back(p.t_s), est.pose.push_back(p.pose());
  // A TUM file always has quaternions; identity ones everywhere mean "no heading".
  est.has_heading = estimate.has_heading() && std::any_of(estimate.poses().begin(), estimate.poses().end(),
                                                          [](const TimedPose& p) { return p.theta_rad != 0.0; });
  out.reference_samples = reference.size();
  out.estimate_samples = estimate.size();
  out.sync.clock_note = "no robot clock: trajectories are compared on their own time stamps";
  EstimateLatency(ref, ref.has_heading(), est, config, out.sync);
  for (auto& t : est.t) t += out.sync.time_offset_s;
  const Pairing pairing = Pair(ref, est, config.max_gap_s);
  if (pairing.t.size() < 2)
    throw InputError("estimate and reference do not overlap in time (after an offset of " +
                     std::to_string(out.sync.time_offset_s) + " s)");
  std::vector<Pose2> poses;
  for (const auto i : pairing.index) poses.push_back(est.pose[i]);
  Fill(out, pairing, AlignAndMeasure(pairing, poses, true_heading && est.has_heading, config));
  out.odometry.note = "no encoder data";
  out.gyro.note = "no gyro data";
  return out;
}

EvaluationResult EvaluateRecording(const Trajectory& reference, const std::vector<TelemetryRecord>& telemetry,
                                   const EvaluationConfig& config) {
  EvaluationResult out;
  const bool true_heading = reference.has_heading();
  const Trajectory ref = PrepareReference(reference, config, out.heading_source);
  out.reference_samples = reference.size();
  out.estimate_samples = telemetry.size();

  // Robot clock order, duplicates (same robot time) dropped.
  std::vector<TelemetryRecord> tel = telemetry;
  std::stable_sort(tel.begin(), tel.end(), [](const TelemetryRecord& a, const TelemetryRecord& b) {
    return a.sample.robot_time_us < b.sample.robot_time_us;
  });
  tel.erase(std::unique(tel.begin(), tel.end(),
                        [](const TelemetryRecord& a, const TelemetryRecord& b) {
                          return a.sample.robot_time_us == b.sample.robot_time_us;
                        }),
            tel.end());
  if (tel.size() < 2) throw InputError("telemetry: fewer than 2 samples with distinct robot times");

  std::vector<ClockPair> pairs;
  for (const auto& r : tel) pairs.push_back({static_cast<double>(r.sample.robot_time_us) * 1e-6, r.host_time_s});
  out.sync.clock = FitClockLowerHull(pairs, &out.sync.clock_note);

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
  EstimateLatency(ref, ref.has_heading(), est, config, out.sync);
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

}  // namespace navcal::core
