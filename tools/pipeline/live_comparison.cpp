#include "tools/pipeline/live_comparison.hpp"

#include <cmath>
#include <utility>

namespace navcal::tools {

LiveComparison::LiveComparison(LiveComparisonConfig config) : config_(std::move(config)) {}

void LiveComparison::AddCamera(double t_s, const Eigen::Vector2d& point_in_floor_m) {
  if (!camera_t_.empty() && t_s <= camera_t_.back()) return;
  camera_t_.push_back(t_s);
  camera_p_.push_back(point_in_floor_m);
  Pair();
}

void LiveComparison::AddOdometry(double t_s, const core::Pose2& odom) {
  // Bounded while the camera has not seen the marker yet: such samples can never be paired.
  constexpr std::size_t kMaxPending = 10000;
  if (pending_.size() >= kMaxPending) pending_.erase(pending_.begin());
  pending_.push_back({t_s, odom});
  Pair();
}

std::optional<Eigen::Vector2d> LiveComparison::CameraAt(double t_s) const {
  if (camera_t_.empty() || t_s < camera_t_.front() || t_s > camera_t_.back()) return std::nullopt;
  const auto it = std::lower_bound(camera_t_.begin(), camera_t_.end(), t_s);
  const auto i = static_cast<std::size_t>(it - camera_t_.begin());
  if (camera_t_[i] == t_s) return camera_p_[i];
  const double t0 = camera_t_[i - 1], t1 = camera_t_[i];
  if (t1 - t0 > config_.max_gap_s) return std::nullopt;
  const double a = (t_s - t0) / (t1 - t0);
  return (1.0 - a) * camera_p_[i - 1] + a * camera_p_[i];
}

void LiveComparison::Pair() {
  if (camera_t_.empty()) return;
  std::size_t used = 0;
  for (; used < pending_.size(); ++used) {
    const Pending& p = pending_[used];
    if (p.t_s > camera_t_.back()) break;  // wait for the camera to pass it
    const auto camera = CameraAt(p.t_s);
    if (!camera) continue;  // before the first fix or in a gap
    if (floor_from_odom_) {
      Score(p.t_s, p.odom, *camera);
    } else {
      pair_t_.push_back(p.t_s);
      pair_odom_.push_back(p.odom);
      pair_camera_.push_back(*camera);
    }
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(used));
  if (!floor_from_odom_) TryAlign();
}

void LiveComparison::TryAlign() {
  if (pair_t_.size() < 2) return;
  const auto& a = config_.alignment;
  if (pair_t_.back() - pair_t_.front() < a.initial_s) return;
  double reach_m = 0.0;
  for (const auto& p : pair_camera_) reach_m = std::max(reach_m, (p - pair_camera_.front()).norm());
  if (reach_m < a.initial_m) return;
  // Retried as pairs arrive; cheap compared with a frame, but not on every sample.
  if (pair_t_.size() < last_align_attempt_ + 8) return;
  last_align_attempt_ = pair_t_.size();
  const auto alignment = core::AlignOdometry(pair_t_, pair_odom_, pair_camera_, {}, a);
  if (!alignment) return;
  floor_from_odom_ = alignment->floor_from_odom;
  figures_.aligned = true;
  for (std::size_t i = 0; i < pair_t_.size(); ++i) Score(pair_t_[i], pair_odom_[i], pair_camera_[i]);
  pair_t_.clear();
  pair_odom_.clear();
  pair_camera_.clear();
}

// Error e against path length s, as core/evaluation/drift.hpp: chords of at least path_step_m plus the
// distance from the last chord end; the rate is the slope through the origin sum s e / sum s^2.
void LiveComparison::Score(double /*t_s*/, const core::Pose2& odom, const Eigen::Vector2d& camera) {
  const core::Pose2 p = *floor_from_odom_ * odom;
  const Eigen::Vector2d point(p.x_m, p.y_m);
  odometry_in_floor_.push_back(point);
  double s = 0.0;
  if (!chord_end_) {
    chord_end_ = camera;
  } else {
    const double d = (camera - *chord_end_).norm();
    if (d >= config_.path_step_m) {
      chord_s_m_ += d;
      chord_end_ = camera;
      s = chord_s_m_;
    } else {
      s = chord_s_m_ + d;
    }
  }
  const double e = (point - camera).norm();
  slope_.Add(s, e);
  figures_.error_m = e;
  figures_.distance_m = s;
  figures_.max_error_m = std::max(figures_.max_error_m, e);
  if (s >= config_.min_distance_m && slope_.ss > 0.0) figures_.rate_m_per_m = slope_.Slope();
}

}  // namespace navcal::tools
