#include "sim/robot/drivers.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace navcal::sim {
namespace {

constexpr double kPi = std::numbers::pi;

// Pure pursuit towards a look-ahead point: kappa = 2 sin(alpha) / L; on the spot while the
// point is far off the heading. The turn-rate limit lowers the speed, keeping the curvature.
DriveCommand SteerTo(const core::Pose2& pose, double tx, double ty, double speed, const PursuitConfig& c) {
  const double dx = tx - pose.x_m, dy = ty - pose.y_m;
  const double distance = std::hypot(dx, dy);
  DriveCommand cmd;
  if (distance < 1e-9) return cmd;
  const double alpha = core::WrapAngle(std::atan2(dy, dx) - pose.theta_rad);
  if (std::abs(alpha) > c.turn_in_place_rad) {
    cmd.omega_rad_s = std::clamp(3.0 * alpha, -c.max_omega_rad_s, c.max_omega_rad_s);
    return cmd;
  }
  const double kappa = 2.0 * std::sin(alpha) / distance;
  cmd.v_m_s = speed;
  cmd.omega_rad_s = speed * kappa;
  if (std::abs(cmd.omega_rad_s) > c.max_omega_rad_s) {
    cmd.omega_rad_s = std::copysign(c.max_omega_rad_s, cmd.omega_rad_s);
    cmd.v_m_s = c.max_omega_rad_s / std::abs(kappa);
  }
  return cmd;
}

}  // namespace

PurePursuitDriver::PurePursuitDriver(std::vector<Waypoint> waypoints, PursuitConfig config, PoseSource source)
    : path_(std::move(waypoints)), config_(config), source_(source) {
  done_ = path_.empty();
}

DriveCommand PurePursuitDriver::Update(const DriverInput& input) {
  if (done_) return {};
  const core::Pose2 pose = source_ == PoseSource::kTrue ? input.true_pose : input.odometry_pose;
  if (segment_ == 0 && path_.size() >= 1 &&
      (path_.size() == 1 || std::hypot(path_[0].x_m - pose.x_m, path_[0].y_m - pose.y_m) > 1e-3)) {
    path_.insert(path_.begin(), Waypoint{pose.x_m, pose.y_m});  // start the route where the robot is
    started_at_robot_ = true;
  }
  if (segment_ == 0) segment_ = 1;  // segment k runs from path_[k-1] to path_[k]
  // Project onto the current segment; move on once past its end.
  double px = pose.x_m, py = pose.y_m;
  double along = 0.0;
  while (true) {
    const Waypoint& a = path_[segment_ - 1];
    const Waypoint& b = path_[segment_];
    const double sx = b.x_m - a.x_m, sy = b.y_m - a.y_m;
    const double length = std::hypot(sx, sy);
    const double t = length > 0 ? ((pose.x_m - a.x_m) * sx + (pose.y_m - a.y_m) * sy) / (length * length) : 1.0;
    if (t >= 1.0 && segment_ + 1 < path_.size()) {
      ++segment_;
      continue;
    }
    along = std::clamp(t, 0.0, 1.0) * length;
    px = a.x_m + std::clamp(t, 0.0, 1.0) * sx;
    py = a.y_m + std::clamp(t, 0.0, 1.0) * sy;
    break;
  }
  // Walk the look-ahead distance along the path from the projection.
  double remaining = config_.lookahead_m;
  double tx = px, ty = py;
  std::size_t k = segment_;
  double offset = along;
  while (true) {
    const Waypoint& a = path_[k - 1];
    const Waypoint& b = path_[k];
    const double length = std::hypot(b.x_m - a.x_m, b.y_m - a.y_m);
    if (length - offset >= remaining || k + 1 == path_.size()) {
      const double s = length > 0 ? std::min(1.0, (offset + remaining) / length) : 1.0;
      tx = a.x_m + s * (b.x_m - a.x_m);
      ty = a.y_m + s * (b.y_m - a.y_m);
      break;
    }
    remaining -= length - offset;
    offset = 0.0;
    ++k;
  }
  const Waypoint& goal = path_.back();
  const double to_goal = std::hypot(goal.x_m - pose.x_m, goal.y_m - pose.y_m);
  if (segment_ + 1 == path_.size() && to_goal < config_.goal_tolerance_m) {
    done_ = true;
    return {};
  }
  CheckDeadline(input.time_s);
  // Slow down on the final approach so that the stop lands on the goal.
  const double speed = std::min(config_.speed_m_s, std::max(0.03, 1.5 * to_goal));
  if (segment_ + 1 == path_.size() && to_goal < config_.lookahead_m) {
    tx = goal.x_m;
    ty = goal.y_m;
  }
  return SteerTo(pose, tx, ty, speed, config_);
}

void PurePursuitDriver::CheckDeadline(double time_s) {
  const Waypoint& a = path_[segment_ - 1];
  const Waypoint& b = path_[segment_];
  if (segment_ != timed_segment_) {
    // A new leg: its time from its straight length at cruise speed.
    leg_budget_s_ =
        config_.timeout_factor * std::hypot(b.x_m - a.x_m, b.y_m - a.y_m) / config_.speed_m_s + config_.timeout_extra_s;
    deadline_s_ = time_s + leg_budget_s_;
    timed_segment_ = segment_;
    return;
  }
  if (time_s <= deadline_s_) return;
  const std::size_t index = started_at_robot_ ? segment_ - 1 : segment_;
  char text[256];
  std::snprintf(text, sizeof text,
                "route waypoint %zu (%.0f, %.0f) mm not reached in %.1f s (%.1f x its leg at %.2f m/s + %.0f s): can "
                "the robot get there?",
                index, b.x_m * 1000.0, b.y_m * 1000.0, leg_budget_s_, config_.timeout_factor, config_.speed_m_s,
                config_.timeout_extra_s);
  throw UnreachableWaypoint(index, text);
}

ScriptedDriver::ScriptedDriver(std::vector<ScriptSegment> segments) : segments_(std::move(segments)) {
  done_ = segments_.empty();
}

DriveCommand ScriptedDriver::Update(const DriverInput& input) {
  if (done_) return {};
  if (!start_s_) start_s_ = input.time_s;
  double t = input.time_s - *start_s_;
  for (const ScriptSegment& s : segments_) {
    if (t < s.duration_s) return {s.v_m_s, s.omega_rad_s, std::nullopt};
    t -= s.duration_s;
  }
  done_ = true;
  return {};
}

UmbmarkDriver::UmbmarkDriver(UmbmarkConfig config) : config_(config) {}

// The square in the odometry frame, starting at its origin heading along +x: corner k (1..4)
// and the heading after leg k. Clockwise turns right.
DriveCommand UmbmarkDriver::Update(const DriverInput& input) {
  if (done_) return {};
  if (!start_) start_ = input.odometry_pose;
  const core::Pose2 pose = start_->Inverse() * input.odometry_pose;
  const double turn = config_.clockwise ? -kPi / 2 : kPi / 2;
  const double leg_heading = leg_ * turn;
  const double s = config_.side_m;
  // Corners: start (0,0), then along the headings 0, turn, 2 turn, 3 turn.
  double cx = 0.0, cy = 0.0;
  for (int k = 0; k <= leg_; ++k) {
    cx += s * std::cos(k * turn);
    cy += s * std::sin(k * turn);
  }
  DriveCommand cmd;
  if (!turning_) {
    const double ux = std::cos(leg_heading), uy = std::sin(leg_heading);
    const double ahead = (cx - pose.x_m) * ux + (cy - pose.y_m) * uy;  // distance left along the leg
    if (ahead <= 0.0005) {
      turning_ = true;
      if (leg_ == 3) {
        done_ = true;  // back on the start: UMBmark measures the return error here
        return {};
      }
    } else {
      // Heading hold on the line of the leg: steer to a point 0.1 m ahead on it.
      const double lx = cx - ux * std::max(0.0, ahead - 0.1), ly = cy - uy * std::max(0.0, ahead - 0.1);
      const double alpha = core::WrapAngle(std::atan2(ly - pose.y_m, lx - pose.x_m) - pose.theta_rad);
      cmd.v_m_s = std::min(config_.speed_m_s, std::max(0.02, 1.2 * ahead));
      cmd.omega_rad_s = std::clamp(4.0 * alpha, -1.0, 1.0);
      return cmd;
    }
  }
  const double target = leg_heading + turn;
  const double error = core::WrapAngle(target - pose.theta_rad);
  // Done within 4 mrad (about half the heading step of one encoder count) or once past the target.
  if (std::abs(error) < 0.004 || error * turn < 0.0) {
    turning_ = false;
    ++leg_;
    return {};
  }
  cmd.omega_rad_s = std::clamp(3.0 * error, -config_.turn_rate_rad_s, config_.turn_rate_rad_s);
  if (std::abs(cmd.omega_rad_s) < 0.05) cmd.omega_rad_s = std::copysign(0.05, error);
  return cmd;
}

HoldAtPointsDriver::HoldAtPointsDriver(std::vector<core::Pose2> points, double hold_s, double settle_s)
    : points_(std::move(points)), hold_s_(hold_s), settle_s_(settle_s) {
  done_ = points_.empty();
}

DriveCommand HoldAtPointsDriver::Update(const DriverInput& input) {
  now_s_ = input.time_s;
  if (done_) return {};
  DriveCommand cmd;
  if (!placed_s_) {
    placed_s_ = input.time_s;
    cmd.place_at = points_[index_];
    return cmd;
  }
  if (input.time_s - *placed_s_ >= settle_s_ + hold_s_) {
    placed_s_.reset();
    if (++index_ == points_.size()) done_ = true;
  }
  return cmd;
}

std::optional<std::size_t> HoldAtPointsDriver::HoldingPoint() const {
  if (done_ || !placed_s_ || now_s_ - *placed_s_ < settle_s_) return std::nullopt;
  return index_;
}

OperatorDriver::OperatorDriver(OperatorConfig config, std::uint64_t master_seed)
    : config_(config), random_(master_seed, "driver.operator") {}

void OperatorDriver::NextLeg(const core::Pose2& pose) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    target_ = {random_.Uniform(config_.x_min_m, config_.x_max_m), random_.Uniform(config_.y_min_m, config_.y_max_m)};
    if (std::hypot(target_.x_m - pose.x_m, target_.y_m - pose.y_m) >= config_.min_leg_m) break;
  }
  speed_m_s_ = random_.Uniform(config_.min_speed_m_s, config_.max_speed_m_s);
  has_target_ = true;
}

DriveCommand OperatorDriver::Update(const DriverInput& input) {
  if (done_) return {};
  const core::Pose2& pose = input.true_pose;
  if (last_pose_) travelled_m_ += std::hypot(pose.x_m - last_pose_->x_m, pose.y_m - last_pose_->y_m);
  last_pose_ = pose;
  if (travelled_m_ >= config_.distance_m) {
    done_ = true;
    return {};
  }
  if (input.time_s < stop_until_s_) return {};
  if (!has_target_) NextLeg(pose);
  const double to_target = std::hypot(target_.x_m - pose.x_m, target_.y_m - pose.y_m);
  if (to_target < 0.05) {
    // Reached: maybe a stop, then the next leg (the operator keeps rolling through the point).
    if (random_.Bernoulli(config_.stop_probability)) stop_until_s_ = input.time_s + config_.stop_s;
    NextLeg(pose);
  }
  PursuitConfig pursuit;
  pursuit.speed_m_s = speed_m_s_;
  pursuit.max_omega_rad_s = 2.0;
  pursuit.turn_in_place_rad = 1.2;
  return SteerTo(pose, target_.x_m, target_.y_m, speed_m_s_, pursuit);
}

}  // namespace navcal::sim
