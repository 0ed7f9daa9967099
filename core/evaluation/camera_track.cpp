#include "core/evaluation/camera_track.hpp"

#include <algorithm>
#include <cmath>

#include "core/base/config_check.hpp"
#include "core/base/error.hpp"
#include "core/base/pose2.hpp"

namespace navcal::core {

void CameraTrackConfig::Validate() const {
  detector.Validate();  // both throw InputError naming the field
  tracker.Validate();
  if (!(std::abs(pair_heading_offset_rad) <= 10.0))
    throw InputError("camera track: pair_heading_offset_rad = " + std::to_string(pair_heading_offset_rad) +
                     " is out of range (|value| <= 10 rad)");
}

CameraTrackAssembler::CameraTrackAssembler(const FloorModel& model, std::vector<Eigen::Vector2d> hull_px,
                                           double pair_heading_offset_rad)
    : model_(model), hull_px_(std::move(hull_px)), pair_heading_offset_rad_(pair_heading_offset_rad) {}

std::optional<TrackPoint> CameraTrackAssembler::Add(std::int64_t frame, double t_s, const TrackingResult& tracked) {
  ++result_.frames;
  result_.events.insert(result_.events.end(), tracked.events.begin(), tracked.events.end());
  std::optional<TrackPoint> robot;
  for (const auto& m : tracked.markers) {
    if (!robot_id_) robot_id_ = m.id;
    TrackPoint p;
    p.frame = frame;
    p.t_s = t_s;
    p.marker = m.led;
    const Eigen::Vector2d pixel(m.led.px, m.led.py);
    p.point_in_floor_m = model_.Map(pixel);
    p.extrapolated = !hull_px_.empty() && !InsideHull(hull_px_, pixel);
    if (m.other_led) {
      // The floor heading from both LEDs mapped: the image direction is not the floor's where the
      // lens distorts or the camera is tilted.
      p.other_in_floor_m = model_.Map(Eigen::Vector2d(m.other_led->px, m.other_led->py));
      const Eigen::Vector2d d = *p.other_in_floor_m - p.point_in_floor_m;
      p.heading_rad = WrapAngle(std::atan2(d.y(), d.x()) - pair_heading_offset_rad_);
    }
    auto at = std::find(tracklet_ids_.begin(), tracklet_ids_.end(), m.id);
    if (at == tracklet_ids_.end()) {
      tracklet_ids_.push_back(m.id);
      result_.tracklets.push_back({m.id, {}, {}});
      at = tracklet_ids_.end() - 1;
    }
    result_.tracklets[static_cast<std::size_t>(at - tracklet_ids_.begin())].points.push_back(p);
    if (m.id != *robot_id_) continue;
    if (p.extrapolated) ++result_.extrapolated;
    result_.points.push_back(p);
    robot = p;
  }
  return robot;
}

namespace {

// Times must increase: a repeated time is dropped. With any measured heading the track has one,
// the points without taking it along the shorter arc between their measured neighbours.
Trajectory TrackOf(const std::vector<TrackPoint>& points) {
  std::vector<TimedPose> poses;
  std::vector<std::optional<double>> heading;
  for (const auto& p : points) {
    if (!poses.empty() && p.t_s <= poses.back().t_s) continue;
    poses.push_back({p.t_s, p.point_in_floor_m.x(), p.point_in_floor_m.y(), 0.0});
    heading.push_back(p.heading_rad);
  }
  const bool has_heading = std::any_of(heading.begin(), heading.end(), [](const auto& h) { return h.has_value(); });
  if (has_heading) {
    std::optional<std::size_t> before;
    for (std::size_t i = 0; i < poses.size(); ++i) {
      if (heading[i]) {
        poses[i].theta_rad = *heading[i];
        before = i;
        continue;
      }
      std::size_t after = i + 1;
      while (after < poses.size() && !heading[after]) ++after;
      if (!before) {
        poses[i].theta_rad = *heading[after];
      } else if (after == poses.size()) {
        poses[i].theta_rad = *heading[*before];
      } else {
        const double u = (poses[i].t_s - poses[*before].t_s) / (poses[after].t_s - poses[*before].t_s);
        poses[i].theta_rad = WrapAngle(*heading[*before] + u * WrapAngle(*heading[after] - *heading[*before]));
      }
    }
  }
  return Trajectory(std::move(poses), has_heading);
}

}  // namespace

CameraTrack CameraTrackAssembler::Finish() {
  result_.track = TrackOf(result_.points);
  for (auto& t : result_.tracklets) t.track = TrackOf(t.points);
  return result_;
}

CameraTracker::CameraTracker(const FloorModel& model, std::vector<Eigen::Vector2d> hull_px,
                             const CameraTrackConfig& config)
    : tracker_(Validated(config).detector, config.tracker),
      assembler_(model, std::move(hull_px), config.pair_heading_offset_rad) {}

std::optional<TrackPoint> CameraTracker::Process(const Frame& frame) {
  last_ = tracker_.Process(frame.image, frame.index, frame.t_s);
  return assembler_.Add(frame.index, frame.t_s, last_);
}

CameraTrack CameraTracker::Finish() { return assembler_.Finish(); }

CameraTrack ReplayCameraTrack(const std::vector<TrackedFrame>& frames, const FloorModel& model,
                              const std::vector<Eigen::Vector2d>& hull_px, double pair_heading_offset_rad) {
  CameraTrackAssembler assembler(model, hull_px, pair_heading_offset_rad);
  for (const auto& f : frames) assembler.Add(f.frame, f.t_s, f.tracked);
  return assembler.Finish();
}

CameraTrack MeasureCameraTrack(FrameSource& source, const FloorModel& model,
                               const std::vector<Eigen::Vector2d>& hull_px, const CameraTrackConfig& config) {
  CameraTracker tracker(model, hull_px, config);
  while (auto frame = source.Next()) tracker.Process(*frame);
  CameraTrack track = tracker.Finish();
  track.corrupt_frames = source.corrupt_frames();
  return track;
}

}  // namespace navcal::core
