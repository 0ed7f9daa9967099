#include "core/evaluation/camera_track.hpp"

namespace navcal::core {

void CameraTrackConfig::Validate() const {
  detector.Validate();
  tracker.Validate();
}

namespace {
const CameraTrackConfig& Validated(const CameraTrackConfig& config) {
  config.Validate();
  return config;
}
}  // namespace

CameraTracker::CameraTracker(const FloorModel& model, std::vector<Eigen::Vector2d> hull_px,
                             const CameraTrackConfig& config)
    : model_(model), hull_px_(std::move(hull_px)), tracker_(Validated(config).detector, config.tracker) {}

std::optional<TrackPoint> CameraTracker::Process(const Frame& frame) {
  ++result_.frames;
  const TrackingResult tracked = tracker_.Process(frame.image, frame.index, frame.t_s);
  result_.events.insert(result_.events.end(), tracked.events.begin(), tracked.events.end());
  for (const auto& m : tracked.markers) {
    if (!robot_id_) robot_id_ = m.id;
    if (m.id != *robot_id_) continue;
    TrackPoint p;
    p.frame = frame.index;
    p.t_s = frame.t_s;
    p.marker = m.led;
    const Eigen::Vector2d pixel(m.led.px, m.led.py);
    p.point_in_floor_m = model_.Map(pixel);
    p.extrapolated = !hull_px_.empty() && !InsideHull(hull_px_, pixel);
    if (p.extrapolated) ++result_.extrapolated;
    result_.points.push_back(p);
    return p;
  }
  return std::nullopt;
}

CameraTrack CameraTracker::Finish() {
  std::vector<TimedPose> poses;
  for (const auto& p : result_.points) {
    if (!poses.empty() && p.t_s <= poses.back().t_s) continue;
    poses.push_back({p.t_s, p.point_in_floor_m.x(), p.point_in_floor_m.y(), 0.0});
  }
  result_.track = Trajectory(std::move(poses), false);
  return result_;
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
