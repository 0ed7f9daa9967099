#include "core/detection/marker_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <optional>
#include <sstream>
#include <tuple>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {

double KeyOf(const Marker& m, LedPairKey key) {
  return key == LedPairKey::kSize ? static_cast<double>(m.area_px) : m.flux;
}

// static_cast<int>(std::lround(x)) (halves away from zero) without the library call, for the
// window's centre and size. x - trunc(x) is exact, so the halves are told exactly.
int RoundToInt(double x) {
  if (!(std::abs(x) < 1e9)) return static_cast<int>(std::lround(x));
  const int t = static_cast<int>(x);
  const double f = x - t;
  return t + (f >= 0.5 ? 1 : 0) - (f <= -0.5 ? 1 : 0);
}

bool SameLed(const Marker& a, const Marker& b) { return a.x0 == b.x0 && a.y0 == b.y0 && a.area_px == b.area_px; }

// A track's window margin is kWindowMisses times its largest recent miss: a miss comes from the
// acceleration the constant-velocity prediction leaves out, which changes little from frame to
// frame, so three times the recent largest holds the next one; min_search_radius_px holds a robot
// stopping dead (4 px: 0.3 m/s at 25 Hz on the paper's 4 mm pixels is 3 px a frame). A window whose
// marker is not where it should be sends the frame to a full-frame search, so a tight window costs
// time when it misses, never a detection.
constexpr double kWindowMisses = 3.0;
// The miss is remembered over about this long (it fades by exp(-dt / memory)), whatever the frame
// rate.
constexpr double kMissMemoryS = 0.5;

// The window margin of a track whose recent largest miss is `miss_px`.
int WindowMargin(double miss_px, const MarkerTrackerConfig& config) {
  const double wanted = std::ceil(kWindowMisses * std::min(miss_px, 1e6));
  return std::clamp(static_cast<int>(wanted), std::min(config.min_search_radius_px, config.search_radius_px),
                    config.search_radius_px);
}

// Asks the memory for the rows that a marker `size_px` wide, with its centre window, covers around
// (px, py), and a row of motion either side: a window's search waits on every row it reads, and a
// frame just come from the camera is in no cache; asked for every window at once, before the first
// is searched, the rows arrive side by side. Two cache lines a row cover the 32 columns around the
// centre that the search reads (FloodCompact's strip).
void PrefetchMarkerRows(const cv::Mat& grey, double px, double py, int size_px) {
  if (grey.cols < 32) return;
  const int cx = std::clamp(RoundToInt(std::clamp(px, -1e6, 1e6)), 16, grey.cols - 16);
  const int cy = RoundToInt(std::clamp(py, -1e6, 1e6));
  const int half = size_px / 2 + 1;
  const int y0 = std::max(0, cy - half);
  const int y1 = std::min(grey.rows - 1, cy + half);
  if (y0 > y1) return;  // the prediction is off the frame
  const auto step = static_cast<std::ptrdiff_t>(grey.step[0]);
  const std::uint8_t* row = grey.ptr<std::uint8_t>(y0) + cx - 16;
  for (int y = y0; y <= y1; ++y, row += step) {
    __builtin_prefetch(row);
    __builtin_prefetch(row + 31);
  }
}

}  // namespace

void LedPairConfig::Validate() const {
  if (enabled && !(min_distance_px >= 0.0 && max_distance_px > min_distance_px)) {
    std::ostringstream message;
    message << "tracker: pair.max_distance_px (> pair.min_distance_px = " << min_distance_px
            << ") = " << max_distance_px << " is out of range";
    throw InputError(message.str());
  }
}

void MarkerTrackerConfig::Validate() const {
  auto bad = [](const std::string& field, double value) {
    std::ostringstream message;
    message << "tracker: " << field << " = " << value << " is out of range";
    throw InputError(message.str());
  };
  if (max_markers < 1) bad("max_markers (>= 1)", max_markers);
  if (search_radius_px < 1) bad("search_radius_px (>= 1)", search_radius_px);
  if (min_search_radius_px < 1) bad("min_search_radius_px (>= 1)", min_search_radius_px);
  if (!(gate_px > 0.0 && gate_px < 1e6)) bad("gate_px (> 0)", gate_px);
  if (!(coast_growth_px_s >= 0.0 && coast_growth_px_s < 1e6)) bad("coast_growth_px_s (>= 0)", coast_growth_px_s);
  if (!(max_speed_px_s >= 0.0 && max_speed_px_s < 1e9)) bad("max_speed_px_s (>= 0)", max_speed_px_s);
  if (!(max_coast_s >= 0.0 && max_coast_s < 1e9)) bad("max_coast_s (>= 0)", max_coast_s);
  if (full_search_every_frames < 0) bad("full_search_every_frames (>= 0)", full_search_every_frames);
  pair.Validate();
}

MarkerTrackerConfig ForIndependentFrames(MarkerTrackerConfig config) {
  config.full_search_every_frames = 1;
  config.max_speed_px_s = 0.0;
  return config;
}

const char* ReasonName(TrackEvent::Reason reason) {
  switch (reason) {
    case TrackEvent::Reason::kNewMarker:
      return "new marker";
    case TrackEvent::Reason::kJump:
      return "jump";
    case TrackEvent::Reason::kOcclusion:
      return "occlusion";
  }
  return "?";
}

// Greedy pairing, strongest LED first: each takes the nearest free weaker LED within the distance
// band. The heading is the direction from the main LED to the other one.
std::vector<TrackedMarker> PairLeds(const std::vector<Marker>& leds, const LedPairConfig& config) {
  std::vector<std::size_t> order(leds.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(),
            [&](std::size_t a, std::size_t b) { return KeyOf(leds[a], config.key) > KeyOf(leds[b], config.key); });
  std::vector<bool> used(leds.size(), false);
  std::vector<TrackedMarker> out;
  for (std::size_t oi = 0; oi < order.size(); ++oi) {
    const std::size_t i = order[oi];
    if (used[i]) continue;
    used[i] = true;
    TrackedMarker unit;
    unit.led = leds[i];
    double best = config.max_distance_px;
    std::optional<std::size_t> partner;
    for (std::size_t oj = oi + 1; oj < order.size(); ++oj) {
      const std::size_t j = order[oj];
      if (used[j]) continue;
      const double d = std::hypot(leds[j].px - leds[i].px, leds[j].py - leds[i].py);
      if (d >= config.min_distance_px && d <= best) {
        best = d;
        partner = j;
      }
    }
    if (partner) {
      used[*partner] = true;
      unit.heading_rad = std::atan2(leds[*partner].py - leds[i].py, leds[*partner].px - leds[i].px);
      unit.other_led = leds[*partner];
    }
    out.push_back(unit);
  }
  return out;
}

MarkerTracker::MarkerTracker(MarkerDetectorConfig detector, MarkerTrackerConfig tracker)
    : detector_(detector), config_(tracker) {
  config_.Validate();
}

void MarkerTracker::MakeUnits(const std::vector<Marker>& leds, std::vector<Unit>& units) {
  units.clear();
  if (!config_.pair.enabled) {
    for (const auto& m : leds) units.push_back({&m, nullptr, m.px, m.py});
    return;
  }
  paired_ = PairLeds(leds, config_.pair);
  for (const auto& t : paired_) units.push_back({&t.led, &t, t.led.px, t.led.py});
}

// Built in place: a TrackedMarker put together on the stack and then copied into the vector made
// the copy's loads wait on the narrower stores that built it (store forwarding fails), a fifth of
// a steady frame's bookkeeping in perf.
// (Field by field into the new element: clang 14 has no parenthesised aggregate initialisation.)
void MarkerTracker::Unit::AddTo(std::vector<TrackedMarker>& markers, int id) const {
  TrackedMarker& m = markers.emplace_back();
  m.id = id;
  if (pair == nullptr) {
    m.led = *led;
  } else {
    m.led = pair->led;
    m.heading_rad = pair->heading_rad;
    m.other_led = pair->other_led;
  }
}

namespace {

// The greedy pass over `pairs` (distance, track, unit), closest first. Where no track and no unit
// is in two pairs, the common case (each marker in its own gate), it takes every pair whatever
// their order, so the sort is skipped. Pairs come grouped by track.
void SortAndAssign(std::vector<std::tuple<double, std::size_t, std::size_t>>& pairs, std::vector<int>& unit_of_track,
                   std::vector<std::uint8_t>& unit_taken) {
  bool conflict = false;
  std::uint64_t units_seen = 0;
  for (std::size_t i = 0; i < pairs.size() && !conflict; ++i) {
    const std::size_t u = std::get<2>(pairs[i]);
    conflict = u >= 64 || (units_seen >> u & 1u) != 0 || (i > 0 && std::get<1>(pairs[i - 1]) == std::get<1>(pairs[i]));
    if (u < 64) units_seen |= std::uint64_t{1} << u;
  }
  if (conflict) std::sort(pairs.begin(), pairs.end());
  for (const auto& [d, k, u] : pairs) {
    if (unit_of_track[k] >= 0 || unit_taken[u]) continue;
    unit_of_track[k] = static_cast<int>(u);
    unit_taken[u] = 1;
  }
}

}  // namespace

// Greedy assignment over (track, unit) pairs, closest first: each track and each unit at most once.
// `distance` returns nullopt for a pair that may not be matched.
template <typename Distance>
void AssignGreedy(std::size_t tracks, std::size_t units, Distance distance, std::vector<int>& unit_of_track,
                  std::vector<std::uint8_t>& unit_taken,
                  std::vector<std::tuple<double, std::size_t, std::size_t>>& pairs) {
  pairs.clear();
  for (std::size_t k = 0; k < tracks; ++k) {
    if (unit_of_track[k] >= 0) continue;
    for (std::size_t u = 0; u < units; ++u) {
      if (unit_taken[u]) continue;
      if (const auto d = distance(k, u)) pairs.emplace_back(*d, k, u);
    }
  }
  SortAndAssign(pairs, unit_of_track, unit_taken);
}

TrackingResult MarkerTracker::Process(const cv::Mat& grey, std::int64_t frame, double t_s) {
  TrackingResult result;
  // Constant-velocity prediction over the time since each track was seen. The window and the
  // gate grow with the time beyond one frame interval: a dropped frame widens them, a steady
  // stream does not.
  auto& predicted = predicted_;
  predicted.clear();
  bool all_healthy = static_cast<int>(tracks_.size()) == config_.max_markers;
  for (const Track& t : tracks_) {
    const double dt = std::max(0.0, t_s - t.last_t_s);
    const double growth = config_.coast_growth_px_s * std::max(0.0, dt - t.interval_s);
    predicted.push_back({t.px + t.vx_px_s * dt, t.py + t.vy_px_s * dt, config_.gate_px + growth, dt, growth, false});
    if (!t.seen_last_frame) all_healthy = false;
  }
  ++frames_since_full_;
  const bool periodic = config_.full_search_every_frames > 0 && frames_since_full_ >= config_.full_search_every_frames;

  auto& leds = leds_;
  leds.clear();
  bool windows_found_all = all_healthy && !periodic;
  if (windows_found_all) {
    const int pair_reach = config_.pair.enabled ? static_cast<int>(std::ceil(config_.pair.max_distance_px)) : 0;
    // The rows every window's marker covers, asked for before the first window is searched.
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      PrefetchMarkerRows(grey, predicted[k].px, predicted[k].py,
                         tracks_[k].extent_px + 2 * detector_.config().weighted_margin_px);
    }
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      const int growth = RoundToInt(std::min(predicted[k].growth_px, 1e4));
      const int reach = WindowMargin(tracks_[k].miss_px, config_) + growth;  // of the marker's centre
      const int half = reach + tracks_[k].extent_px + pair_reach;
      // Auto mode samples the floor over the widest window, where the marker is a small share of
      // the pixels (of a tight window it is up to a sixth, which lifts the median).
      const int floor_half = config_.search_radius_px + growth + tracks_[k].extent_px + pair_reach;
      const double cx_px = std::clamp(predicted[k].px, -1e6, 1e6);
      const double cy_px = std::clamp(predicted[k].py, -1e6, 1e6);
      const int cx = RoundToInt(cx_px);
      const int cy = RoundToInt(cy_px);
      auto& found = window_;
      detector_.Detect(grey, cv::Rect(cx - half, cy - half, 2 * half + 1, 2 * half + 1),
                       cv::Rect(cx - floor_half, cy - floor_half, 2 * floor_half + 1, 2 * floor_half + 1), found);
      // The window holds the track's marker only if some marker lies within reach of the prediction
      // (one the window's edge cuts is not reported at all).
      const bool holds = std::any_of(found.markers.begin(), found.markers.end(), [&](const Marker& m) {
        return std::abs(m.px - cx_px) <= reach && std::abs(m.py - cy_px) <= reach;
      });
      if (!holds) {
        windows_found_all = false;
        break;
      }
      for (const auto& m : found.markers) {
        if (std::none_of(leds.begin(), leds.end(), [&](const Marker& o) { return SameLed(o, m); })) leds.push_back(m);
      }
    }
  }
  if (!windows_found_all) {
    // Start, a missed window, a coasting track or the periodic search: the whole frame, now.
    leds = detector_.Detect(grey).markers;
    result.full_frame_search = true;
    frames_since_full_ = 0;
  }
  auto& units = units_;
  MakeUnits(leds, units);  // most LED-like first
  auto& unit_of_track = unit_of_track_;
  auto& unit_taken = unit_taken_;
  unit_of_track.assign(tracks_.size(), -1);
  unit_taken.assign(units.size(), 0);
  const auto distance_to = [&](std::size_t u, double px, double py) {
    return std::hypot(units[u].led->px - px, units[u].led->py - py);
  };
  // 1. Within the gate of a prediction (a unit farther along either axis is not looked at), by
  // squared distances: the order and the gate of the distances (to rounding), without a hypot per
  // pair. The units are taken in column order from the first that can lie within the gate (1 px of
  // slack for the rounding of the bounds; the test on each axis is exact), not every unit for
  // every track; the pairs' order within a track does not matter to SortAndAssign.
  auto& by_x = units_by_x_;
  by_x.resize(units.size());
  std::iota(by_x.begin(), by_x.end(), std::size_t{0});
  std::sort(by_x.begin(), by_x.end(), [&](std::size_t a, std::size_t b) { return units[a].px < units[b].px; });
  auto& pairs = pairs_;
  pairs.clear();
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    const double gate = predicted[k].gate;
    const double from_px = predicted[k].px - gate - 1.0;
    const double to_px = predicted[k].px + gate + 1.0;
    auto it = std::partition_point(by_x.begin(), by_x.end(), [&](std::size_t u) { return units[u].px < from_px; });
    for (; it != by_x.end() && units[*it].px <= to_px; ++it) {
      const std::size_t u = *it;
      const double dx = units[u].px - predicted[k].px;
      if (std::abs(dx) > gate) continue;
      const double dy = units[u].py - predicted[k].py;
      if (std::abs(dy) > gate) continue;
      const double d2 = dx * dx + dy * dy;
      if (d2 <= gate * gate) pairs.emplace_back(d2, k, u);
    }
  }
  SortAndAssign(pairs, unit_of_track, unit_taken);
  // 2. Re-acquisition: a track not matched takes the nearest unexplained detection it can have
  // reached since it was last seen (skipped in the common case: every track matched).
  if (std::count(unit_of_track.begin(), unit_of_track.end(), -1) > 0 &&
      std::count(unit_taken.begin(), unit_taken.end(), 0) > 0) {
    for (std::size_t k = 0; k < tracks_.size(); ++k) predicted[k].reacquired = unit_of_track[k] < 0;
    AssignGreedy(
        tracks_.size(), units.size(),
        [&](std::size_t k, std::size_t u) -> std::optional<double> {
          const double d = distance_to(u, tracks_[k].px, tracks_[k].py);
          const double reach = config_.gate_px + config_.max_speed_px_s * predicted[k].unseen_s;
          if (config_.max_speed_px_s == 0.0 || d <= reach) return d;
          return std::nullopt;
        },
        unit_of_track, unit_taken, pairs_);
    for (std::size_t k = 0; k < tracks_.size(); ++k) predicted[k].reacquired &= unit_of_track[k] >= 0;
  }

  // Tracks are updated in place and those kept moved up over the lost ones, in id order.
  std::size_t kept = 0;
  double fade_dt = -1.0;  // the dt `fade` was computed for
  double fade = 1.0;
  result.markers.reserve(tracks_.size() + units.size());  // one allocation a frame, not one per doubling
  const std::size_t tracks_before = tracks_.size();
  for (std::size_t k = 0; k < tracks_before; ++k) {
    Track& t = tracks_[k];
    const auto keep = [&] {
      if (kept != k) tracks_[kept] = t;
      ++kept;
    };
    if (unit_of_track[k] >= 0) {
      const Unit& unit = units[static_cast<std::size_t>(unit_of_track[k])];
      const double dt = t_s - t.last_t_s;
      if (predicted[k].reacquired || !(dt > 0.0)) {
        t.vx_px_s = t.vy_px_s = 0.0;  // the path while unseen is unknown: start the motion model afresh
        t.miss_px = config_.search_radius_px / kWindowMisses;
      } else {
        t.vx_px_s = (unit.led->px - t.px) / dt;
        t.vy_px_s = (unit.led->py - t.py) / dt;
        const double dx = unit.led->px - predicted[k].px;
        const double dy = unit.led->py - predicted[k].py;
        if (dt != fade_dt) {  // the tracks of a frame mostly share their dt: one exp a frame
          fade_dt = dt;
          fade = std::exp(-dt / kMissMemoryS);
        }
        t.miss_px = std::max(std::sqrt(dx * dx + dy * dy), t.miss_px * fade);
      }
      t.interval_s = std::max(0.0, dt);
      t.px = unit.led->px;
      t.py = unit.led->py;
      t.last_t_s = t_s;
      t.seen_last_frame = true;
      t.extent_px = std::max(unit.led->width_px, unit.led->height_px);
      result.reacquired += predicted[k].reacquired;
      unit.AddTo(result.markers, t.id);
      keep();
    } else if (t_s - t.last_t_s > config_.max_coast_s) {
      result.events.push_back({TrackEvent::Kind::kLoss, TrackEvent::Reason::kOcclusion, t.id, frame, t_s, t.px, t.py});
    } else {
      t.seen_last_frame = false;  // a jump may end it below
      keep();
    }
  }
  tracks_.resize(kept);
  // 3. Detections no track explains, most LED-like first: a new track while one is free; else
  // the marker jumped farther than it can have moved, so the nearest unseen track ends now and a
  // new one starts in its place.
  for (std::size_t u = 0; u < units.size(); ++u) {
    if (unit_taken[u]) continue;
    auto reason = TrackEvent::Reason::kNewMarker;
    if (static_cast<int>(tracks_.size()) >= config_.max_markers) {
      std::optional<std::size_t> nearest;
      for (std::size_t k = 0; k < tracks_.size(); ++k) {
        if (tracks_[k].seen_last_frame) continue;
        if (!nearest ||
            distance_to(u, tracks_[k].px, tracks_[k].py) < distance_to(u, tracks_[*nearest].px, tracks_[*nearest].py)) {
          nearest = k;
        }
      }
      if (!nearest) continue;  // every track is seen: more candidates than markers
      const Track& old = tracks_[*nearest];
      result.events.push_back({TrackEvent::Kind::kLoss, TrackEvent::Reason::kJump, old.id, frame, t_s, old.px, old.py});
      tracks_.erase(tracks_.begin() + static_cast<std::ptrdiff_t>(*nearest));
      reason = TrackEvent::Reason::kJump;
    }
    Track t;
    t.id = next_id_++;
    t.px = units[u].led->px;
    t.py = units[u].led->py;
    t.last_t_s = t_s;
    t.extent_px = std::max(units[u].led->width_px, units[u].led->height_px);
    t.miss_px = config_.search_radius_px / kWindowMisses;  // the whole window until its misses are known
    tracks_.push_back(t);
    unit_taken[u] = 1;
    units[u].AddTo(result.markers, t.id);
    result.events.push_back({TrackEvent::Kind::kLock, reason, t.id, frame, t_s, t.px, t.py});
  }
  // Tracks are kept in id order and new ones take the next ids, so this is nearly always sorted already.
  const auto by_id = [](const TrackedMarker& a, const TrackedMarker& b) { return a.id < b.id; };
  if (!std::is_sorted(result.markers.begin(), result.markers.end(), by_id)) {
    std::sort(result.markers.begin(), result.markers.end(), by_id);
  }
  return result;
}

}  // namespace navcal::core
