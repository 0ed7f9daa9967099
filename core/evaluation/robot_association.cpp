#include "core/evaluation/robot_association.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <utility>

#include "core/base/config_check.hpp"
#include "core/evaluation/clock_sync.hpp"

namespace navcal::core {

void AssociationConfig::Validate() const {
  ConfigCheck check("association");
  AssociationConfigFields(check, *this);
}

std::vector<TelemetryStream> SplitByRobot(const std::vector<TelemetryRecord>& records) {
  std::vector<TelemetryStream> streams;
  std::map<int, std::size_t> index;
  for (const auto& r : records) {
    auto [it, added] = index.try_emplace(r.sample.robot_id, streams.size());
    if (added) streams.push_back({r.sample.robot_id, {}});
    streams[it->second].records.push_back(r);
  }
  return streams;
}

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A sampled signal, linearly interpolated; nullopt outside it or inside a gap longer than max_gap.
struct Signal {
  std::vector<double> t, v;
  std::optional<double> At(double ti, double max_gap_s) const {
    if (t.size() < 2 || ti < t.front() || ti > t.back()) return std::nullopt;
    auto j = static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), ti) - t.begin());
    if (j >= t.size()) j = t.size() - 1;
    const double dt = t[j] - t[j - 1];
    if (dt > max_gap_s) return std::nullopt;
    const double u = dt > 0.0 ? (ti - t[j - 1]) / dt : 0.0;
    return v[j - 1] + u * (v[j] - v[j - 1]);
  }
};

/// A telemetry stream as speed and turn rate on the host clock (robot stamps through the
/// stream's own lower-hull clock fit: the minimum-delay line; what lag remains is searched).
struct StreamMotion {
  Signal speed;  ///< odometry speed, m/s
  Signal turn;   ///< gyro z when the stream has one, else the odometry heading rate, rad/s
};

StreamMotion MotionOfStream(const TelemetryStream& stream, const AssociationConfig& c) {
  const std::vector<TelemetryRecord> tel = InRobotTimeOrder(stream.records);
  StreamMotion out;
  if (tel.size() < 3) return out;
  const std::vector<ClockPair> pairs = ClockPairs(tel);
  const auto clock = FitClockLowerHull(pairs);
  Signal x, y, heading, gyro;  // heading unwrapped to a continuous function
  bool has_gyro = false;
  for (std::size_t i = 0; i < tel.size(); ++i) {
    const auto& s = tel[i].sample;
    double t = clock ? clock->HostTime(pairs[i].robot_time_s) : tel[i].host_time_s;
    if (!x.t.empty()) t = std::max(t, x.t.back() + 1e-9);  // receive times may repeat without a clock fit
    const double theta = static_cast<double>(s.theta_urad) * 1e-6;
    for (Signal* sig : {&x, &y, &heading, &gyro}) sig->t.push_back(t);
    x.v.push_back(static_cast<double>(s.x_um) * 1e-6);
    y.v.push_back(static_cast<double>(s.y_um) * 1e-6);
    heading.v.push_back(heading.v.empty() ? theta : heading.v.back() + WrapAngle(theta - heading.v.back()));
    gyro.v.push_back(static_cast<double>(s.gyro_z_urad_s) * 1e-6);
    has_gyro |= s.gyro_z_urad_s != 0;
  }
  const double h = c.rate_half_window_s, gap = 1e9;  // telemetry gaps: rates are bridged, the speed is smooth
  for (std::size_t i = 0; i < x.t.size(); ++i) {
    const double t = x.t[i];
    const double lo = std::max(x.t.front(), t - h), hi = std::min(x.t.back(), t + h);
    if (!(hi > lo)) continue;
    const double vx = (*x.At(hi, gap) - *x.At(lo, gap)) / (hi - lo);
    const double vy = (*y.At(hi, gap) - *y.At(lo, gap)) / (hi - lo);
    out.speed.t.push_back(t);
    out.speed.v.push_back(std::hypot(vx, vy));
    out.turn.t.push_back(t);
    out.turn.v.push_back(has_gyro ? gyro.v[i] : (*heading.At(hi, gap) - *heading.At(lo, gap)) / (hi - lo));
  }
  return out;
}

/// A tracklet as speed and turn rate on the comparison grid.
struct TrackletMotion {
  std::vector<double> t;                    ///< grid times, host seconds
  std::vector<double> speed;                ///< m/s
  std::vector<std::optional<double>> turn;  ///< rad/s where it is measured
  double span_s = 0.0;                      ///< first to last camera sample, seconds
  double moving_s = 0.0;                    ///< grid time spent moving, seconds
  double start_s = 0.0, end_s = 0.0;
};

// Speed: |p(t+h) - p(t-h)| / 2h. Turn rate: the heading's central difference for a two-LED track;
// for one LED the course's, course(t) = direction of p(t+h) - p(t-h), differenced over t +- h where
// the speed is above course_min_speed (the course of a standing LED is noise).
TrackletMotion MotionOfTracklet(const Tracklet& tracklet, const AssociationConfig& c) {
  TrackletMotion m;
  const Trajectory& tr = tracklet.track;
  if (tr.size() < 2) return m;
  m.start_s = tr.StartTime();
  m.end_s = tr.EndTime();
  m.span_s = m.end_s - m.start_s;
  const double h = c.rate_half_window_s, g = c.max_gap_s;
  auto velocity = [&](double t) -> std::optional<Eigen::Vector2d> {
    const auto a = tr.PositionAt(t - h, g), b = tr.PositionAt(t + h, g);
    if (!a || !b) return std::nullopt;
    return Eigen::Vector2d((*b - *a) / (2.0 * h));
  };
  for (double t = std::ceil(m.start_s / c.grid_period_s) * c.grid_period_s; t <= m.end_s; t += c.grid_period_s) {
    const auto v = velocity(t);
    if (!v) continue;
    std::optional<double> turn;
    if (tr.has_heading()) {
      const auto a = tr.HeadingAt(t - h, g), b = tr.HeadingAt(t + h, g);
      if (a && b) turn = WrapAngle(*b - *a) / (2.0 * h);
    } else {
      const auto va = velocity(t - h), vb = velocity(t + h);
      if (va && vb && va->norm() > c.course_min_speed_m_s && vb->norm() > c.course_min_speed_m_s)
        turn = WrapAngle(std::atan2(vb->y(), vb->x()) - std::atan2(va->y(), va->x())) / (2.0 * h);
    }
    m.t.push_back(t);
    m.speed.push_back(v->norm());
    m.turn.push_back(turn);
    const bool moving =
        v->norm() > c.moving_speed_m_s || (tr.has_heading() && turn && std::abs(*turn) > c.moving_turn_rad_s);
    if (moving) m.moving_s += c.grid_period_s;
  }
  return m;
}

/// The likelihood of one tracklet under one stream, at the best lag.
struct PairCost {
  double cost = kInfinity;  ///< nats; infinite when the stream does not overlap enough
  double lag_s = 0.0;
  double rms_speed_m_s = 0.0, rms_turn_rad_s = 0.0;
};

double Weight(const AssociationConfig& c) { return std::min(1.0, c.grid_period_s / c.correlation_time_s); }

/// Samples of both channels together: what every hypothesis of a tracklet is charged over.
std::size_t ChannelSamples(const TrackletMotion& m) {
  return m.t.size() + static_cast<std::size_t>(
                          std::count_if(m.turn.begin(), m.turn.end(), [](const auto& w) { return w.has_value(); }));
}

// cost = w/2 * sum over channel samples of min(r^2 / sigma^2, max_chi2), where a sample the stream
// does not cover is charged unknown_chi2 (as "no stream" is), so every hypothesis of one tracklet is
// charged over the same samples; w = grid / correlation time turns correlated grid samples into
// independent evidence. Minimised over the lags in +-max_lag_s on the grid.
PairCost CostOf(const TrackletMotion& m, const StreamMotion& s, const AssociationConfig& c) {
  PairCost best;
  if (m.t.empty() || s.speed.t.size() < 2) return best;
  const int steps = static_cast<int>(std::floor(c.max_lag_s / c.grid_period_s + 1e-9));
  const double tel_gap = 1e9;
  for (int k = -steps; k <= steps; ++k) {
    const double lag = k * c.grid_period_s;
    double chi2 = 0.0, ss_v = 0.0, ss_w = 0.0;
    std::size_t covered = 0, n_w = 0;
    for (std::size_t i = 0; i < m.t.size(); ++i) {
      const double t = m.t[i] + lag;
      const auto v = s.speed.At(t, tel_gap);
      if (!v) {
        chi2 += c.unknown_chi2 * (m.turn[i] ? 2.0 : 1.0);
        continue;
      }
      ++covered;
      const double rv = m.speed[i] - *v;
      ss_v += rv * rv;
      chi2 += std::min(c.max_chi2, rv * rv / (c.speed_sigma_m_s * c.speed_sigma_m_s));
      if (m.turn[i]) {
        const double rw = *m.turn[i] - *s.turn.At(t, tel_gap);
        ss_w += rw * rw;
        ++n_w;
        chi2 += std::min(c.max_chi2, rw * rw / (c.turn_sigma_rad_s * c.turn_sigma_rad_s));
      }
    }
    if (static_cast<double>(covered) * c.grid_period_s < c.min_overlap_s) continue;
    const double cost = 0.5 * Weight(c) * chi2;
    if (cost < best.cost) {
      best.cost = cost;
      best.lag_s = lag;
      best.rms_speed_m_s = std::sqrt(ss_v / static_cast<double>(covered));
      best.rms_turn_rad_s = n_w > 0 ? std::sqrt(ss_w / static_cast<double>(n_w)) : 0.0;
    }
  }
  return best;
}

/// The most probable labelling of tracklets (sorted by start) with robots or "none" (label
/// `none`), such that tracklets overlapping in time carry different robots: dynamic programming
/// over the tracklets in start order, the state being the robots held by tracklets still running
/// (an interval graph, so the state is small: at most the tracklets in view at once).
struct Labelling {
  double cost = kInfinity;
  std::vector<int> labels;
};

Labelling BestLabelling(const std::vector<double>& start, const std::vector<double>& end,
                        const std::vector<std::vector<double>>& cost, int none, int forced_index, int forced_label) {
  struct State {
    std::vector<std::pair<std::size_t, int>> active;  // (tracklet, robot) still running
    double cost = 0.0;
    int parent = -1;
    int label = 0;
  };
  const std::size_t n = start.size();
  std::vector<std::vector<State>> steps(n + 1);
  steps[0].push_back({});
  for (std::size_t i = 0; i < n; ++i) {
    std::map<std::vector<std::pair<std::size_t, int>>, std::size_t> seen;
    for (std::size_t p = 0; p < steps[i].size(); ++p) {
      const State& s = steps[i][p];
      std::vector<std::pair<std::size_t, int>> running;
      for (const auto& a : s.active)
        if (start[i] < end[a.first]) running.push_back(a);
      for (int l = 0; l <= none; ++l) {
        if (static_cast<int>(i) == forced_index && l != forced_label) continue;
        const double c = cost[i][static_cast<std::size_t>(l)];
        if (!std::isfinite(c)) continue;
        if (l != none && std::any_of(running.begin(), running.end(), [l](const auto& a) { return a.second == l; }))
          continue;
        auto active = running;
        if (l != none) active.emplace_back(i, l);
        const double total = s.cost + c;
        const auto [it, added] = seen.try_emplace(active, steps[i + 1].size());
        if (added) {
          steps[i + 1].push_back({std::move(active), total, static_cast<int>(p), l});
        } else if (total < steps[i + 1][it->second].cost) {
          steps[i + 1][it->second].cost = total;
          steps[i + 1][it->second].parent = static_cast<int>(p);
          steps[i + 1][it->second].label = l;
        }
      }
    }
  }
  Labelling out;
  if (steps[n].empty()) return out;
  std::size_t best = 0;
  for (std::size_t k = 1; k < steps[n].size(); ++k)
    if (steps[n][k].cost < steps[n][best].cost) best = k;
  out.cost = steps[n][best].cost;
  out.labels.assign(n, none);
  int at = static_cast<int>(best);
  for (std::size_t i = n; i > 0; --i) {
    const State& s = steps[i][static_cast<std::size_t>(at)];
    out.labels[i - 1] = s.label;
    at = s.parent;
  }
  return out;
}

std::string Format(const char* format, double a, double b = 0.0, double c = 0.0) {
  char text[160];
  std::snprintf(text, sizeof(text), format, a, b, c);
  return text;
}

}  // namespace

// Tracklets are compared with streams by their motion, not their position: the odometry frame's
// place on the floor is unknown, and speed and turn rate do not depend on it. Each pair's cost is
// a negative log-likelihood (CostOf); "no stream" costs unknown_chi2 per sample. The labelling
// minimising the total cost under the overlap constraint is found exactly (BestLabelling), and
// each tracklet's confidence is the posterior of its label from the max-marginals:
//   P(label_i = l) ~ exp(-C*(l)), C*(l) the best total cost with tracklet i forced to l,
// so that an exchange of two robots whose motion is the same costs nothing and gives 0.5 each.
AssociationResult AssociateTracks(const std::vector<Tracklet>& tracklets, const std::vector<TelemetryStream>& streams,
                                  const AssociationConfig& config) {
  config.Validate();
  AssociationResult out;
  std::vector<StreamMotion> stream_motion;
  for (const auto& s : streams) stream_motion.push_back(MotionOfStream(s, config));
  const int robots = static_cast<int>(streams.size()), none = robots;

  std::vector<TrackletMotion> motion;
  std::vector<std::size_t> eligible;  // tracklets that can be told apart, in start order
  for (std::size_t i = 0; i < tracklets.size(); ++i) {
    motion.push_back(MotionOfTracklet(tracklets[i], config));
    TrackletMatch match;
    match.track_id = tracklets[i].track_id;
    if (motion[i].span_s < config.min_tracklet_s || motion[i].t.empty()) {
      match.note = Format("too short to tell (%.2f s, at least %.2f s)", motion[i].span_s, config.min_tracklet_s);
    } else if (motion[i].moving_s < config.min_moving_s) {
      match.note =
          Format("too still to tell (moving %.2f s, at least %.2f s)", motion[i].moving_s, config.min_moving_s);
    } else {
      eligible.push_back(i);
    }
    out.tracklets.push_back(match);
  }
  std::stable_sort(eligible.begin(), eligible.end(),
                   [&](std::size_t a, std::size_t b) { return motion[a].start_s < motion[b].start_s; });

  std::vector<double> start, end;
  std::vector<std::vector<double>> cost;
  std::vector<std::vector<PairCost>> pair;
  for (const std::size_t i : eligible) {
    start.push_back(motion[i].start_s);
    end.push_back(motion[i].end_s);
    std::vector<PairCost> row;
    std::vector<double> c;
    for (const auto& s : stream_motion) {
      row.push_back(CostOf(motion[i], s, config));
      c.push_back(row.back().cost);
    }
    c.push_back(0.5 * Weight(config) * config.unknown_chi2 * static_cast<double>(ChannelSamples(motion[i])));
    cost.push_back(std::move(c));
    pair.push_back(std::move(row));
  }
  const Labelling best = BestLabelling(start, end, cost, none, -1, 0);
  for (std::size_t k = 0; k < eligible.size(); ++k) {
    TrackletMatch& match = out.tracklets[eligible[k]];
    const int label = best.labels[k];
    // Max-marginal posterior of the chosen label against every other one.
    double others = 0.0, runner_up = kInfinity;
    int runner_label = none;
    for (int l = 0; l <= none; ++l) {
      if (l == label || !std::isfinite(cost[k][static_cast<std::size_t>(l)])) continue;
      const double c = BestLabelling(start, end, cost, none, static_cast<int>(k), l).cost;
      if (!std::isfinite(c)) continue;
      others += std::exp(-(c - best.cost));
      if (c < runner_up) runner_up = c, runner_label = l;
    }
    match.confidence = 1.0 / (1.0 + others);
    match.cost = cost[k][static_cast<std::size_t>(label)];
    const std::string runner =
        !std::isfinite(runner_up)
            ? "no alternative"
            : (runner_label == none
                   ? std::string("runner-up: no stream")
                   : "runner-up: robot " + std::to_string(streams[static_cast<std::size_t>(runner_label)].robot_id)) +
                  Format(" (+%.1f nats)", runner_up - best.cost);
    if (label == none) {
      // The best-fitting stream, to say how far off it is.
      int closest = -1;
      for (int l = 0; l < robots; ++l)
        if (closest < 0 || pair[k][static_cast<std::size_t>(l)].cost < pair[k][static_cast<std::size_t>(closest)].cost)
          closest = l;
      match.note = "motion matches no telemetry stream";
      if (closest >= 0 && std::isfinite(pair[k][static_cast<std::size_t>(closest)].cost)) {
        const PairCost& p = pair[k][static_cast<std::size_t>(closest)];
        match.note += " (closest: robot " + std::to_string(streams[static_cast<std::size_t>(closest)].robot_id) +
                      Format(", speed RMS %.3f m/s, turn RMS %.3f rad/s)", p.rms_speed_m_s, p.rms_turn_rad_s);
      }
      match.note += "; " + runner;
    } else {
      const PairCost& p = pair[k][static_cast<std::size_t>(label)];
      match.robot_id = streams[static_cast<std::size_t>(label)].robot_id;
      match.lag_s = p.lag_s;
      match.rms_speed_m_s = p.rms_speed_m_s;
      match.rms_turn_rad_s = p.rms_turn_rad_s;
      match.note = runner;
    }
  }

  // Each stream's robot: its tracklets joined in time.
  for (int r = 0; r < robots; ++r) {
    RobotAssociation robot;
    robot.robot_id = streams[static_cast<std::size_t>(r)].robot_id;
    std::vector<std::size_t> mine;
    for (std::size_t k = 0; k < eligible.size(); ++k)
      if (best.labels[k] == r) mine.push_back(eligible[k]);  // already in start order
    double weight = 0.0, weighted = 0.0;
    bool heading = !mine.empty();
    std::vector<TimedPose> poses;
    for (const std::size_t i : mine) {
      robot.track_ids.push_back(tracklets[i].track_id);
      weight += motion[i].span_s;
      weighted += motion[i].span_s * out.tracklets[i].confidence;
      heading = heading && tracklets[i].track.has_heading();
      for (const auto& p : tracklets[i].track.poses())
        if (poses.empty() || p.t_s > poses.back().t_s) poses.push_back(p);
    }
    robot.confidence = weight > 0.0 ? weighted / weight : 0.0;
    if (!heading)
      for (auto& p : poses) p.theta_rad = 0.0;
    robot.track = Trajectory(std::move(poses), heading);
    out.robots.push_back(std::move(robot));
  }
  return out;
}

}  // namespace navcal::core
