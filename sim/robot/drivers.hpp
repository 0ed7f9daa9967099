#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/error.hpp"
#include "core/base/pose2.hpp"
#include "sim/base/random.hpp"

namespace navcal::sim {

/// What a driver sees at each control period.
struct DriverInput {
  double time_s = 0.0;        ///< host (simulation) time, seconds
  core::Pose2 true_pose;      ///< exact axle-midpoint pose in the floor frame (what an operator sees)
  core::Pose2 odometry_pose;  ///< the firmware's own odometry pose, odometry frame
};

/// What a driver asks for.
struct DriveCommand {
  double v_m_s = 0.0;                   ///< linear speed, m/s
  double omega_rad_s = 0.0;             ///< turn rate, rad/s (counter-clockwise positive)
  std::optional<core::Pose2> place_at;  ///< teleport the robot here first (a person places it)
};

/// Produces motion commands at the firmware's control rate.
class Driver {
 public:
  virtual ~Driver() = default;
  virtual DriveCommand Update(const DriverInput& input) = 0;
  virtual bool Done() const = 0;
  /// The index of the point the robot is held at and settled on, if any (calibration).
  virtual std::optional<std::size_t> HoldingPoint() const { return std::nullopt; }
};

/// A point of a route in the floor frame, metres.
struct Waypoint {
  double x_m = 0.0;
  double y_m = 0.0;
};

/// Pure pursuit tuning.
struct PursuitConfig {
  double speed_m_s = 0.25;         ///< cruise speed, m/s
  double lookahead_m = 0.12;       ///< look-ahead distance, metres
  double max_omega_rad_s = 2.5;    ///< turn-rate limit, rad/s
  double turn_in_place_rad = 1.0;  ///< rotate on the spot while the target is this far off the heading, rad
  double goal_tolerance_m = 0.01;  ///< the last waypoint counts as reached within this, metres
  /// A waypoint must be reached within timeout_factor * distance / speed_m_s + timeout_extra_s of
  /// leaving the previous one (distance: the straight leg, metres); otherwise the drive fails
  /// with UnreachableWaypoint. Turning on the spot and the slow final approach fit in the extra.
  double timeout_factor = 2.0;
  double timeout_extra_s = 10.0;  ///< seconds
};

/// A route waypoint the robot could not reach in its time (a corner on the field's edge, behind
/// a wall): bad input of the scenario, never an endless drive. The message names the waypoint by
/// its 0-based index in the route, its position and the time it was given.
class UnreachableWaypoint : public core::InputError {
 public:
  UnreachableWaypoint(std::size_t index, const std::string& message) : core::InputError(message), index_(index) {}
  std::size_t index() const { return index_; }

 private:
  std::size_t index_;
};

/// Which pose a closed-loop driver steers by.
enum class PoseSource { kTrue, kOdometry };

/// Pure pursuit along a polyline of waypoints: the look-ahead point is found on the path ahead of
/// the robot's projection, curvature kappa = 2 sin(alpha) / L.
class PurePursuitDriver : public Driver {
 public:
  PurePursuitDriver(std::vector<Waypoint> waypoints, PursuitConfig config = {}, PoseSource source = PoseSource::kTrue);
  DriveCommand Update(const DriverInput& input) override;
  bool Done() const override { return done_; }

 private:
  void CheckDeadline(double time_s);

  std::vector<Waypoint> path_;
  PursuitConfig config_;
  PoseSource source_;
  std::size_t segment_ = 0;
  bool started_at_robot_ = false;  // path_[0] is the robot's start, not a route waypoint
  std::size_t timed_segment_ = 0;  // the segment whose deadline runs
  double leg_budget_s_ = 0.0;
  double deadline_s_ = 0.0;
  bool done_ = false;
};

/// One open-loop piece of a script.
struct ScriptSegment {
  double v_m_s = 0.0;        ///< m/s
  double omega_rad_s = 0.0;  ///< rad/s
  double duration_s = 0.0;   ///< seconds
};

/// Plays (v, omega, duration) segments, open loop, then stops.
class ScriptedDriver : public Driver {
 public:
  explicit ScriptedDriver(std::vector<ScriptSegment> segments);
  DriveCommand Update(const DriverInput& input) override;
  bool Done() const override { return done_; }

 private:
  std::vector<ScriptSegment> segments_;
  std::optional<double> start_s_;
  bool done_ = false;
};

/// UMBmark (Borenstein and Feng 1996): a square driven by the robot's own odometry, clockwise or
/// counter-clockwise, stopping on its start; the return error reveals E_d and E_b.
struct UmbmarkConfig {
  double side_m = 1.0;           ///< side of the square, metres (the paper's field allows about 1.2 m)
  bool clockwise = false;        ///< direction
  double speed_m_s = 0.2;        ///< straight-leg speed, m/s
  double turn_rate_rad_s = 1.0;  ///< turn-on-the-spot rate, rad/s
};
class UmbmarkDriver : public Driver {
 public:
  explicit UmbmarkDriver(UmbmarkConfig config);
  DriveCommand Update(const DriverInput& input) override;
  bool Done() const override { return done_; }

 private:
  UmbmarkConfig config_;
  std::optional<core::Pose2> start_;  // odometry pose at the first update: the square's frame
  int leg_ = 0;                       // 0..3
  bool turning_ = false;
  bool done_ = false;
};

/// The calibration procedure: the robot is placed at each point (teleport), held still for
/// settle_s + hold_s; HoldingPoint() names the point during the hold part.
class HoldAtPointsDriver : public Driver {
 public:
  HoldAtPointsDriver(std::vector<core::Pose2> points, double hold_s, double settle_s = 0.2);
  DriveCommand Update(const DriverInput& input) override;
  bool Done() const override { return done_; }
  std::optional<std::size_t> HoldingPoint() const override;

 private:
  std::vector<core::Pose2> points_;
  double hold_s_;
  double settle_s_;
  std::size_t index_ = 0;
  std::optional<double> placed_s_;
  double now_s_ = 0.0;
  bool done_ = false;
};

/// The operator's long drive: random waypoints in a rectangle of the floor (with a margin),
/// random cruise speeds, now and then a stop, steered by the true pose (the operator sees the
/// robot), until the true path is `distance_m` long.
struct OperatorConfig {
  double x_min_m = 0.25;          ///< field rectangle the route stays in, floor frame, metres
  double x_max_m = 1.98;          ///< metres
  double y_min_m = 0.25;          ///< metres
  double y_max_m = 1.38;          ///< metres
  double distance_m = 40.0;       ///< length of the drive, metres
  double min_leg_m = 0.3;         ///< shortest distance between successive waypoints, metres
  double min_speed_m_s = 0.15;    ///< m/s
  double max_speed_m_s = 0.3;     ///< m/s
  double stop_probability = 0.1;  ///< chance of a stop at a waypoint
  double stop_s = 1.0;            ///< length of a stop, seconds
};
class OperatorDriver : public Driver {
 public:
  OperatorDriver(OperatorConfig config, std::uint64_t master_seed);
  DriveCommand Update(const DriverInput& input) override;
  bool Done() const override { return done_; }

 private:
  void NextLeg(const core::Pose2& pose);

  OperatorConfig config_;
  RandomStream random_;  // "driver.operator"
  Waypoint target_;
  double speed_m_s_ = 0.2;
  double travelled_m_ = 0.0;
  std::optional<core::Pose2> last_pose_;
  double stop_until_s_ = -1.0;
  bool has_target_ = false;
  bool done_ = false;
};

}  // namespace navcal::sim
