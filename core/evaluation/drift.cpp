#include "core/evaluation/drift.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "core/base/angles.hpp"
#include "core/base/error.hpp"
#include "core/evaluation/slope.hpp"

namespace navcal::core {

void DriftConfig::Validate() const {
  const auto bad = [](const std::string& field, double value) {
    throw InputError("drift " + field + ": " + std::to_string(value) + " is out of range");
  };
  for (std::size_t i = 0; i < segment_lengths_m.size(); ++i)
    if (!(segment_lengths_m[i] > 0.0) || !std::isfinite(segment_lengths_m[i]))
      bad("segment_lengths_m[" + std::to_string(i) + "]", segment_lengths_m[i]);
  if (segment_definition == SegmentDefinition::kNavcal && segment_lengths_m.empty())
    throw InputError("drift segment_lengths_m: empty (give at least one length)");
  if (!(segment_step_m > 0.0) || !std::isfinite(segment_step_m)) bad("segment_step_m", segment_step_m);
  if (!(segment_heading_window_m > 0.0) || !std::isfinite(segment_heading_window_m))
    bad("segment_heading_window_m", segment_heading_window_m);
  for (std::size_t i = 0; i < reanchor_thresholds_m.size(); ++i)
    if (!(reanchor_thresholds_m[i] > 0.0) || !std::isfinite(reanchor_thresholds_m[i]))
      bad("reanchor_thresholds_m[" + std::to_string(i) + "]", reanchor_thresholds_m[i]);
  if (bootstrap_replicates < 0) bad("bootstrap_replicates", bootstrap_replicates);
  if (bootstrap_blocks < 1) bad("bootstrap_blocks", bootstrap_blocks);
  if (!(min_distance_m >= 0.0) || !std::isfinite(min_distance_m)) bad("min_distance_m", min_distance_m);
  if (!(path_step_m >= 0.0) || !std::isfinite(path_step_m)) bad("path_step_m", path_step_m);
}

double SlopeThroughOrigin(const std::vector<double>& s, const std::vector<double>& e) {
  SlopeSums sums;
  for (std::size_t i = 0; i < s.size(); ++i) sums.Add(s[i], e[i]);
  return sums.Slope();
}

// Circular block bootstrap (Politis & Romano 1992): draw block starts uniformly from all n
// positions, blocks of length l wrapping around the end, concatenated until n samples; refit the
// slope. The plain moving-block scheme under-samples both ends of the path, and the end carries
// the largest s and so most of the slope's variance: it gave 80-85% coverage, this ~95%; the 2.5% and 97.5% quantiles
// of the refits are the interval. std::mt19937_64 is specified bit for bit by the standard, and the start is drawn by
// modulo (not a distribution object, whose output differs between libraries).
std::pair<double, double> BootstrapSlopeInterval(const std::vector<double>& s, const std::vector<double>& e,
                                                 int replicates, int blocks, std::uint64_t seed) {
  const std::size_t n = s.size();
  if (n < 2 || replicates < 2) {
    const double k = SlopeThroughOrigin(s, e);
    return {k, k};
  }
  const std::size_t l = std::max<std::size_t>(1, n / static_cast<std::size_t>(std::max(1, blocks)));
  const std::uint64_t starts = n;
  std::mt19937_64 rng(seed);
  std::vector<double> slopes;
  slopes.reserve(static_cast<std::size_t>(replicates));
  for (int r = 0; r < replicates; ++r) {
    double se = 0.0, ss = 0.0;
    std::size_t taken = 0;
    while (taken < n) {
      const std::size_t start = static_cast<std::size_t>(rng() % starts);
      for (std::size_t i = start; i < start + l && taken < n; ++i, ++taken) {
        const std::size_t j = i % n;
        se += s[j] * e[j], ss += s[j] * s[j];
      }
    }
    slopes.push_back(ss > 0.0 ? se / ss : 0.0);
  }
  std::sort(slopes.begin(), slopes.end());
  const auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(slopes.size() - 1);
    const auto i = static_cast<std::size_t>(std::floor(pos));
    const double u = pos - static_cast<double>(i);
    return i + 1 < slopes.size() ? slopes[i] * (1.0 - u) + slopes[i + 1] * u : slopes[i];
  };
  return {quantile(0.025), quantile(0.975)};
}

void WidenRateInterval(DriftResult& drift, double std) {
  if (!drift.rate || !drift.rate_ci_lo || !drift.rate_ci_hi || !(std > 0.0)) return;
  const double z = 1.959964 * std;
  drift.rate_ci_lo = *drift.rate - std::hypot(*drift.rate - *drift.rate_ci_lo, z);
  drift.rate_ci_hi = *drift.rate + std::hypot(*drift.rate_ci_hi - *drift.rate, z);
}

std::vector<double> ChordPathLengths(const std::vector<Pose2>& path, double step_m) {
  std::vector<double> s(path.size(), 0.0);
  std::size_t anchor = 0;
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double d = std::hypot(path[i].x_m - path[anchor].x_m, path[i].y_m - path[anchor].y_m);
    if (d >= step_m) {
      length += d, anchor = i;
      s[i] = length;
    } else {
      s[i] = length + d;  // partial chord: exact on a straight line, bounded by step_m on noise
    }
  }
  return s;
}

std::vector<SegmentError> KittiSegmentErrors(const std::vector<Eigen::Isometry3d>& reference,
                                             const std::vector<Eigen::Isometry3d>& estimate, SegmentsSummary& summary) {
  summary = {};
  summary.definition = "kitti";
  const std::size_t n = std::min(reference.size(), estimate.size());
  std::vector<double> dist(n, 0.0);
  for (std::size_t i = 1; i < n; ++i)
    dist[i] = dist[i - 1] + (reference[i].translation() - reference[i - 1].translation()).norm();
  std::vector<SegmentError> per_length;
  for (const double length : kKittiSegmentLengthsM) per_length.push_back({length, 0, 0.0, 0.0});
  double pooled_t = 0.0, pooled_r = 0.0;
  for (std::size_t first = 0; first < n; first += kKittiStepFrames) {
    for (auto& seg : per_length) {
      std::size_t last = first;
      while (last < n && !(dist[last] > dist[first] + seg.length_m)) ++last;
      if (last >= n) continue;
      const Eigen::Isometry3d delta_ref = reference[first].inverse() * reference[last];
      const Eigen::Isometry3d delta_est = estimate[first].inverse() * estimate[last];
      const Eigen::Isometry3d error = delta_est.inverse() * delta_ref;
      const double d = 0.5 * (error.linear().trace() - 1.0);
      const double r = std::acos(std::clamp(d, -1.0, 1.0)) / seg.length_m;
      const double t = error.translation().norm() / seg.length_m;
      seg.translation_pct += t, seg.rotation_deg_per_m += r, ++seg.count;
      pooled_t += t, pooled_r += r, ++summary.count;
    }
  }
  for (auto& seg : per_length)
    if (seg.count > 0) {
      seg.translation_pct *= 100.0 / static_cast<double>(seg.count);
      seg.rotation_deg_per_m *= kDegPerRad / static_cast<double>(seg.count);
    }
  if (summary.count > 0) {
    summary.translation_pct = 100.0 * pooled_t / static_cast<double>(summary.count);
    summary.rotation_deg_per_m = kDegPerRad * pooled_r / static_cast<double>(summary.count);
  } else {
    summary.note = "the path (" + std::to_string(n > 0 ? dist[n - 1] : 0.0) +
                   " m) is shorter than the shortest KITTI segment (100 m)";
  }
  return per_length;
}

namespace {

// The drift slope from path lengths and errors: through the origin, once the path is long enough.
std::optional<double> RateOfErrors(const std::vector<double>& s, const std::vector<double>& e,
                                   const DriftConfig& config, std::string* why) {
  if (s.empty() || s.back() < config.min_distance_m) {
    if (why)
      *why = "path of " + std::to_string(s.empty() ? 0.0 : s.back()) + " m is shorter than " +
             std::to_string(config.min_distance_m) + " m";
    return std::nullopt;
  }
  return SlopeThroughOrigin(s, e);
}

}  // namespace

std::optional<double> DriftRate(const std::vector<Pose2>& reference, const std::vector<Pose2>& estimate,
                                const DriftConfig& config, std::string* why) {
  const std::size_t n = std::min(reference.size(), estimate.size());
  const std::vector<double> s = ChordPathLengths(
      std::vector<Pose2>(reference.begin(), reference.begin() + static_cast<long>(n)), config.path_step_m);
  std::vector<double> e(n);
  for (std::size_t i = 0; i < n; ++i)
    e[i] = std::hypot(estimate[i].x_m - reference[i].x_m, estimate[i].y_m - reference[i].y_m);
  return RateOfErrors(s, e, config, why);
}

DriftResult EvaluateDrift(const std::vector<double>& t_s, const std::vector<Pose2>& reference,
                          const std::vector<Pose2>& estimate, bool has_heading, const DriftConfig& config) {
  DriftResult out;
  out.has_heading = has_heading;
  const std::size_t n = std::min({t_s.size(), reference.size(), estimate.size()});
  if (n == 0) {
    out.rate_note = "no paired samples";
    return out;
  }
  const std::vector<double> s = ChordPathLengths(
      std::vector<Pose2>(reference.begin(), reference.begin() + static_cast<long>(n)), config.path_step_m);
  std::vector<double> e(n, 0.0), h(n, 0.0);
  double sum_e2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    e[i] = std::hypot(estimate[i].x_m - reference[i].x_m, estimate[i].y_m - reference[i].y_m);
    h[i] = has_heading ? WrapAngle(estimate[i].theta_rad - reference[i].theta_rad) : 0.0;
    out.errors.push_back({t_s[i], s[i], e[i], h[i]});
    out.max_error_m = std::max(out.max_error_m, e[i]);
    out.max_heading_error_rad = std::max(out.max_heading_error_rad, std::abs(h[i]));
    sum_e2 += e[i] * e[i];
  }
  out.distance_m = s[n - 1];
  out.duration_s = t_s[n - 1] - t_s[0];
  out.final_error_m = e[n - 1];
  out.final_heading_error_rad = h[n - 1];
  out.rms_error_m = std::sqrt(sum_e2 / static_cast<double>(n));

  out.rate = RateOfErrors(s, e, config, &out.rate_note);
  if (out.rate) {
    const auto [lo, hi] =
        BootstrapSlopeInterval(s, e, config.bootstrap_replicates, config.bootstrap_blocks, config.bootstrap_seed);
    out.rate_ci_lo = out.rate_bootstrap_ci_lo = lo;
    out.rate_ci_hi = out.rate_bootstrap_ci_hi = hi;
    if (has_heading) out.heading_rate_rad_per_m = SlopeThroughOrigin(s, h);
  }

  // KITTI segments: E = (Xr_i^-1 Xr_j)^-1 (Xe_i^-1 Xe_j), j the first sample L further along;
  // |t_E| = |dp_ref - R_ref,i R_est,i^T dp_est|. Without a reference heading R_ref,i R_est,i^T is
  // the estimate's local heading error at i: the rotation that best maps the estimate's positions
  // onto the reference's within +-segment_heading_window_m of path around i (centred 2-D fit).
  // Comparing the displacements in the floor frame instead would charge every segment with the
  // heading error accumulated before it (on the paper run 6% at 0.5 m against 0.3% exact).
  std::vector<double> local_rotation(n, 0.0);
  if (!has_heading) {
    std::size_t lo = 0, hi = 0;
    for (std::size_t i = 0; i < n; ++i) {
      while (s[lo] < s[i] - config.segment_heading_window_m) ++lo;
      while (hi + 1 < n && s[hi + 1] <= s[i] + config.segment_heading_window_m) ++hi;
      double mex = 0, mey = 0, mrx = 0, mry = 0;
      for (std::size_t k = lo; k <= hi; ++k)
        mex += estimate[k].x_m, mey += estimate[k].y_m, mrx += reference[k].x_m, mry += reference[k].y_m;
      const double count = static_cast<double>(hi - lo + 1);
      mex /= count, mey /= count, mrx /= count, mry /= count;
      double dot = 0.0, cross = 0.0;
      for (std::size_t k = lo; k <= hi; ++k) {
        const double ax = estimate[k].x_m - mex, ay = estimate[k].y_m - mey;
        const double bx = reference[k].x_m - mrx, by = reference[k].y_m - mry;
        dot += ax * bx + ay * by;
        cross += ax * by - ay * bx;
      }
      local_rotation[i] = std::atan2(cross, dot);
    }
  }
  for (const double length : config.segment_lengths_m) {
    SegmentError seg;
    seg.length_m = length;
    double sum_t = 0.0, sum_r = 0.0;
    std::size_t j = 0;
    double next_start = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      if (s[i] < next_start) continue;
      next_start = s[i] + config.segment_step_m;
      j = std::max(j, i);
      while (j < n && s[j] < s[i] + length) ++j;
      if (j >= n) break;
      if (has_heading) {
        const Pose2 rr = reference[i].Inverse() * reference[j];
        const Pose2 ee = estimate[i].Inverse() * estimate[j];
        const Pose2 err = rr.Inverse() * ee;
        sum_t += std::hypot(err.x_m, err.y_m) / length;
        sum_r += std::abs(err.theta_rad) / length;
      } else {
        const double c = std::cos(local_rotation[i]), sn = std::sin(local_rotation[i]);
        const double ex = estimate[j].x_m - estimate[i].x_m, ey = estimate[j].y_m - estimate[i].y_m;
        const double rx = reference[j].x_m - reference[i].x_m, ry = reference[j].y_m - reference[i].y_m;
        sum_t += std::hypot(rx - (c * ex - sn * ey), ry - (sn * ex + c * ey)) / length;
      }
      ++seg.count;
    }
    if (seg.count > 0) {
      seg.translation_pct = 100.0 * sum_t / static_cast<double>(seg.count);
      seg.rotation_deg_per_m = has_heading ? sum_r / static_cast<double>(seg.count) * kDegPerRad : 0.0;
    }
    out.segments.push_back(seg);
  }
  SegmentsSummary& summary = out.segments_summary;
  summary.definition = "navcal";
  double sum_t = 0.0, sum_r = 0.0;
  for (const auto& seg : out.segments)
    if (seg.count > 0) sum_t += seg.translation_pct, sum_r += seg.rotation_deg_per_m, ++summary.count;
  if (summary.count > 0) {
    summary.translation_pct = sum_t / static_cast<double>(summary.count);
    if (has_heading) summary.rotation_deg_per_m = sum_r / static_cast<double>(summary.count);
  } else {
    summary.note = "the path is shorter than every segment length";
  }

  for (const double bound : config.reanchor_thresholds_m) {
    Reanchor r;
    r.threshold_m = bound;
    for (std::size_t i = 0; i < n; ++i)
      if (e[i] > bound) {
        r.distance_m = s[i];
        r.time_s = t_s[i] - t_s[0];
        break;
      }
    if (out.rate && *out.rate > 0.0) r.predicted_distance_m = bound / *out.rate;
    out.reanchor.push_back(r);
  }
  return out;
}

}  // namespace navcal::core
