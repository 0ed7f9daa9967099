#include "core/evaluation/trajectory.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "core/base/error.hpp"
#include "core/base/input_limits.hpp"

namespace navcal::core {

Trajectory::Trajectory(std::vector<TimedPose> poses, bool has_heading)
    : poses_(std::move(poses)), has_heading_(has_heading) {
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const auto& p = poses_[i];
    if (!std::isfinite(p.t_s) || !std::isfinite(p.x_m) || !std::isfinite(p.y_m) || !std::isfinite(p.theta_rad))
      throw std::invalid_argument("trajectory sample " + std::to_string(i) + " is not finite");
    if (i > 0 && !(p.t_s > poses_[i - 1].t_s))
      throw std::invalid_argument("trajectory times not strictly increasing at sample " + std::to_string(i));
  }
}

std::optional<std::size_t> Trajectory::Bracket(double t_s, double max_gap_s) const {
  if (poses_.empty() || !(t_s >= poses_.front().t_s) || !(t_s <= poses_.back().t_s)) return std::nullopt;
  if (poses_.size() == 1) return 0;
  auto it = std::upper_bound(poses_.begin(), poses_.end(), t_s, [](double t, const TimedPose& p) { return t < p.t_s; });
  std::size_t i = static_cast<std::size_t>(it - poses_.begin());
  i = i == 0 ? 0 : i - 1;
  if (i + 1 >= poses_.size()) i = poses_.size() - 2;
  if (poses_[i + 1].t_s - poses_[i].t_s > max_gap_s && t_s != poses_[i].t_s && t_s != poses_[i + 1].t_s)
    return std::nullopt;
  return i;
}

std::optional<Eigen::Vector2d> Trajectory::PositionAt(double t_s, double max_gap_s) const {
  const auto i = Bracket(t_s, max_gap_s);
  if (!i) return std::nullopt;
  if (poses_.size() == 1) return poses_[0].position();
  const auto& a = poses_[*i];
  const auto& b = poses_[*i + 1];
  const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
  return a.position() + u * (b.position() - a.position());
}

std::optional<double> Trajectory::HeadingAt(double t_s, double max_gap_s) const {
  if (!has_heading_) return std::nullopt;
  const auto i = Bracket(t_s, max_gap_s);
  if (!i) return std::nullopt;
  if (poses_.size() == 1) return poses_[0].theta_rad;
  const auto& a = poses_[*i];
  const auto& b = poses_[*i + 1];
  const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
  return WrapAngle(a.theta_rad + u * WrapAngle(b.theta_rad - a.theta_rad));
}

std::optional<Pose2> Trajectory::PoseAt(double t_s, double max_gap_s) const {
  const auto p = PositionAt(t_s, max_gap_s);
  if (!p) return std::nullopt;
  return Pose2{p->x(), p->y(), has_heading_ ? *HeadingAt(t_s, max_gap_s) : 0.0};
}

std::vector<double> Trajectory::UnwrappedHeadings() const {
  std::vector<double> h(poses_.size(), 0.0);
  for (std::size_t i = 0; i < poses_.size(); ++i)
    h[i] = i == 0 ? poses_[0].theta_rad : h[i - 1] + WrapAngle(poses_[i].theta_rad - poses_[i - 1].theta_rad);
  return h;
}

Trajectory Trajectory::Smoothed(double window_s) const {
  if (window_s <= 0.0 || poses_.size() < 3) return *this;
  const auto h = UnwrappedHeadings();
  // Prefix sums make each window mean O(1); the window is found by binary search.
  const std::size_t n = poses_.size();
  std::vector<double> px(n + 1, 0.0), py(n + 1, 0.0), ph(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    px[i + 1] = px[i] + poses_[i].x_m;
    py[i + 1] = py[i] + poses_[i].y_m;
    ph[i + 1] = ph[i] + h[i];
  }
  const auto by_time = [](const TimedPose& p, double t) { return p.t_s < t; };
  std::vector<TimedPose> out = poses_;
  for (std::size_t i = 0; i < n; ++i) {
    // A centred window must stay symmetric near the ends, or the ends shift in time.
    const double t = poses_[i].t_s;
    const double reach = std::min({window_s / 2.0, t - poses_.front().t_s, poses_.back().t_s - t});
    const auto lo = static_cast<std::size_t>(std::lower_bound(poses_.begin(), poses_.end(), t - reach - 1e-9, by_time) -
                                             poses_.begin());
    const auto hi = static_cast<std::size_t>(std::lower_bound(poses_.begin(), poses_.end(), t + reach + 1e-9, by_time) -
                                             poses_.begin());
    const std::size_t top = std::max(hi, i + 1);
    const double count = static_cast<double>(top - lo);
    out[i].x_m = (px[top] - px[lo]) / count;
    out[i].y_m = (py[top] - py[lo]) / count;
    if (has_heading_) out[i].theta_rad = WrapAngle((ph[top] - ph[lo]) / count);
  }
  return Trajectory(std::move(out), has_heading_);
}

Trajectory Trajectory::WithMotionHeading(double half_window_s, double min_speed_m_s) const {
  std::vector<TimedPose> out = poses_;
  double held = 0.0;
  bool have = false;
  std::vector<bool> valid(poses_.size(), false);
  for (std::size_t i = 0; i < poses_.size(); ++i) {
    const double t = poses_[i].t_s;
    const double ta = std::max(StartTime(), t - half_window_s), tb = std::min(EndTime(), t + half_window_s);
    if (tb - ta <= 0.0) continue;
    const Eigen::Vector2d d = *PositionAt(tb) - *PositionAt(ta);
    if (d.norm() / (tb - ta) >= min_speed_m_s) {
      held = std::atan2(d.y(), d.x());
      have = true;
      valid[i] = true;
    }
    out[i].theta_rad = held;
  }
  // Samples before the first motion take the first valid heading.
  if (have) {
    std::size_t first = 0;
    while (!valid[first]) ++first;
    for (std::size_t i = 0; i < first; ++i) out[i].theta_rad = out[first].theta_rad;
  }
  return Trajectory(std::move(out), true);
}

PoseTrack ToPoseTrack(const Trajectory& trajectory) {
  PoseTrack track;
  track.has_orientation = trajectory.has_heading();
  for (const auto& p : trajectory.poses())
    track.poses.push_back(PlanarPose(p.t_s, p.x_m, p.y_m, trajectory.has_heading() ? p.theta_rad : 0.0));
  return track;
}

Trajectory PlanarTrajectory(const PoseTrack& track) {
  std::vector<TimedPose> poses;
  for (const auto& p : track.poses)
    poses.push_back({p.t_s, p.position_m.x(), p.position_m.y(), track.has_orientation ? YawOf(p.orientation) : 0.0});
  try {
    return Trajectory(std::move(poses), track.has_orientation);
  } catch (const std::invalid_argument& e) {
    throw InputError(track.source + ": " + e.what());
  }
}

}  // namespace navcal::core
