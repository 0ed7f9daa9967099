#include "core/evaluation/camera_track.hpp"

#include "core/base/config_check.hpp"

namespace navcal::core {

void CameraTrackConfig::Validate() const {
  detector.Validate();  // both throw InputError naming the field
  tracker.Validate();
}

CameraTrackAssembler::CameraTrackAssembler(const FloorModel& model, std::vector<Eigen::Vector2d> hull_px)
    : model_(model), hull_px_(std::move(hull_px)) {}

std::optional<TrackPoint> CameraTrackAssembler::Add(std::int64_t frame, double t_s, const TrackingResult& tracked) {
  ++result_.frames;
  result_.events.insert(result_.events.end(), tracked.events.begin(), tracked.events.end());
  for (const auto& m : tracked.markers) {
    if (!robot_id_) robot_id_ = m.id;
    if (m.id != *robot_id_) continue;
    TrackPoint p;
    p.frame = frame;
    p.t_s = t_s;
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

CameraTrack CameraTrackAssembler::Finish() {
  std::vector<TimedPose> poses;
  for (const auto& p : result_.points) {
    if (!poses.empty() && p.t_s <= poses.back().t_s) continue;
    poses.push_back({p.t_s, p.point_in_floor_m.x(), p.point_in_floor_m.y(), 0.0});
  }
  result_.track = Trajectory(std::move(poses), false);
  return result_;
}

CameraTracker::CameraTracker(const FloorModel& model, std::vector<Eigen::Vector2d> hull_px,
                             const CameraTrackConfig& config)
    : tracker_(Validated(config).detector, config.tracker), assembler_(model, std::move(hull_px)) {}

std::optional<TrackPoint> CameraTracker::Process(const Frame& frame) {
  last_ = tracker_.Process(frame.image, frame.index, frame.t_s);
  return assembler_.Add(frame.index, frame.t_s, last_);
}

CameraTrack CameraTracker::Finish() { return assembler_.Finish(); }

CameraTrack ReplayCameraTrack(const std::vector<TrackedFrame>& frames, const FloorModel& model,
                              const std::vector<Eigen::Vector2d>& hull_px) {
  CameraTrackAssembler assembler(model, hull_px);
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
