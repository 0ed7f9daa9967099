#include "core/detection/marker_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {

double KeyOf(const Marker& m, LedPairKey key) {
  return key == LedPairKey::kSize ? static_cast<double>(m.area_px) : m.flux;
}

bool SameLed(const Marker& a, const Marker& b) { return a.x0 == b.x0 && a.y0 == b.y0 && a.area_px == b.area_px; }

}  // namespace

std::optional<std::string> MarkerTrackerConfig::Validate() const {
  auto bad = [](const std::string& field, double value) {
    return std::optional<std::string>("tracker: " + field + " = " + std::to_string(value) + " is out of range");
  };
  if (max_markers < 1) return bad("max_markers (>= 1)", max_markers);
  if (search_radius_px < 1) return bad("search_radius_px (>= 1)", search_radius_px);
  if (!(coast_growth_px >= 0.0)) return bad("coast_growth_px (>= 0)", coast_growth_px);
  if (!(gate_px > 0.0)) return bad("gate_px (> 0)", gate_px);
  if (max_coast_frames < 0) return bad("max_coast_frames (>= 0)", max_coast_frames);
  if (full_search_every_frames < 0) return bad("full_search_every_frames (>= 0)", full_search_every_frames);
  if (pair.enabled && !(pair.min_distance_px >= 0.0 && pair.max_distance_px > pair.min_distance_px)) {
    return bad("pair.max_distance_px (> pair.min_distance_px)", pair.max_distance_px);
  }
  return std::nullopt;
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
    }
    out.push_back(unit);
  }
  return out;
}

MarkerTracker::MarkerTracker(MarkerDetectorConfig detector, MarkerTrackerConfig tracker)
    : detector_(detector), config_(tracker) {
  if (auto error = config_.Validate()) throw InputError(*error);
}

std::vector<MarkerTracker::Unit> MarkerTracker::MakeUnits(const std::vector<Marker>& leds) const {
  std::vector<Unit> units;
  if (!config_.pair.enabled) {
    for (const auto& m : leds) units.push_back({m, std::nullopt});
    return units;
  }
  for (auto& t : PairLeds(leds, config_.pair)) units.push_back({t.led, t.heading_rad});
  return units;
}

TrackingResult MarkerTracker::Process(const cv::Mat& grey, std::int64_t frame, double t_s) {
  TrackingResult result;
  // Constant-velocity prediction, in pixels per frame.
  struct Prediction {
    double px, py, gate;
  };
  std::vector<Prediction> predicted;
  predicted.reserve(tracks_.size());
  bool all_healthy = static_cast<int>(tracks_.size()) == config_.max_markers;
  for (const Track& t : tracks_) {
    const double df = static_cast<double>(frame - t.last_frame);
    predicted.push_back({t.px + t.vx * df, t.py + t.vy * df, config_.gate_px + config_.coast_growth_px * t.missed});
    if (t.missed > 0) all_healthy = false;
  }
  ++frames_since_full_;
  const bool periodic = config_.full_search_every_frames > 0 && frames_since_full_ >= config_.full_search_every_frames;

  std::vector<Marker> leds;
  bool windows_found_all = all_healthy && !periodic;
  if (windows_found_all) {
    const int pair_reach = config_.pair.enabled ? static_cast<int>(std::ceil(config_.pair.max_distance_px)) : 0;
    for (std::size_t k = 0; k < tracks_.size(); ++k) {
      const int half = config_.search_radius_px + tracks_[k].extent_px + pair_reach;
      const int cx = static_cast<int>(std::lround(predicted[k].px));
      const int cy = static_cast<int>(std::lround(predicted[k].py));
      const auto found = detector_.Detect(grey, cv::Rect(cx - half, cy - half, 2 * half + 1, 2 * half + 1));
      if (found.markers.empty()) {
        windows_found_all = false;
        break;
      }
      for (const auto& m : found.markers) {
        if (std::none_of(leds.begin(), leds.end(), [&](const Marker& o) { return SameLed(o, m); })) leds.push_back(m);
      }
    }
  }
  if (!windows_found_all) {
    // Start, loss or a missed window: search the whole frame.
    leds = detector_.Detect(grey).markers;
    result.full_frame_search = true;
    frames_since_full_ = 0;
  }
  const auto units = MakeUnits(leds);

  // Greedy assignment over all (track, unit) pairs within the gate, closest first.
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    for (std::size_t u = 0; u < units.size(); ++u) {
      const double d = std::hypot(units[u].led.px - predicted[k].px, units[u].led.py - predicted[k].py);
      if (d <= predicted[k].gate) pairs.emplace_back(d, k, u);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> unit_of_track(tracks_.size(), -1);
  std::vector<bool> unit_taken(units.size(), false);
  for (const auto& [d, k, u] : pairs) {
    if (unit_of_track[k] >= 0 || unit_taken[u]) continue;
    unit_of_track[k] = static_cast<int>(u);
    unit_taken[u] = true;
  }

  std::vector<Track> kept;
  kept.reserve(tracks_.size() + units.size());
  for (std::size_t k = 0; k < tracks_.size(); ++k) {
    Track t = tracks_[k];
    if (unit_of_track[k] >= 0) {
      const Unit& unit = units[static_cast<std::size_t>(unit_of_track[k])];
      const double df = static_cast<double>(std::max<std::int64_t>(1, frame - t.last_frame));
      t.vx = (unit.led.px - t.px) / df;
      t.vy = (unit.led.py - t.py) / df;
      t.px = unit.led.px;
      t.py = unit.led.py;
      t.last_frame = frame;
      t.missed = 0;
      t.extent_px = std::max(unit.led.width_px, unit.led.height_px);
      result.markers.push_back({t.id, unit.led, unit.heading_rad});
      kept.push_back(t);
    } else if (++t.missed > config_.max_coast_frames) {
      result.events.push_back({TrackEvent::Kind::kLoss, t.id, frame, t_s, t.px, t.py});
    } else {
      kept.push_back(t);
    }
  }
  for (std::size_t u = 0; u < units.size(); ++u) {
    if (unit_taken[u] || static_cast<int>(kept.size()) >= config_.max_markers) continue;
    Track t;
    t.id = next_id_++;
    t.px = units[u].led.px;
    t.py = units[u].led.py;
    t.last_frame = frame;
    t.extent_px = std::max(units[u].led.width_px, units[u].led.height_px);
    kept.push_back(t);
    result.markers.push_back({t.id, units[u].led, units[u].heading_rad});
    result.events.push_back({TrackEvent::Kind::kLock, t.id, frame, t_s, t.px, t.py});
  }
  tracks_ = std::move(kept);
  std::sort(result.markers.begin(), result.markers.end(),
            [](const TrackedMarker& a, const TrackedMarker& b) { return a.id < b.id; });
  return result;
}

}  // namespace navcal::core
