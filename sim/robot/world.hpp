#pragma once

#include <array>
#include <cstdint>
#include <memory>

#include "core/base/pose2.hpp"
#include "sim/robot/robot_config.hpp"

namespace navcal::sim {

/// The spin state of one driven wheel: the robot model's own state, not the chassis motion,
/// so that encoders see slip.
struct WheelState {
  double angle_rad = 0.0;   ///< cumulative wheel rotation, radians (forward positive)
  double rate_rad_s = 0.0;  ///< wheel spin rate, rad/s
  double travel_m =
      0.0;  ///< cumulative distance the chassis moved along the wheel's heading at its contact point, metres
  double true_radius_m = 0.0;  ///< the real radius, metres
};

/// The top-down physical world: a Box2D chassis on a frictionless floor (zero gravity, fixed
/// step), driven by traction impulses at the two wheel contact points. Box2D stays inside
/// world.cpp. Index 0 is the left wheel, 1 the right.
class World {
 public:
  /// `start` is the axle-midpoint pose in the floor frame; `master_seed` feeds the micro-slip
  /// streams ("floor.micro_slip_left", "floor.micro_slip_right").
  World(const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Advances one fixed step of `step_s` with the given torques on the wheel shafts (N m):
  /// wheel spin, traction limited by mu N, lateral grip, casters, walls.
  void Step(const std::array<double, 2>& wheel_torque_nm);

  /// Axle-midpoint pose in the floor frame (metres, radians; heading unwrapped).
  core::Pose2 AxlePose() const;
  /// Unwrapped heading, radians (AxlePose wraps it).
  double heading_rad() const;
  /// Chassis velocity of the axle midpoint in the floor frame, m/s, and yaw rate, rad/s.
  std::array<double, 3> AxleVelocity() const;
  const WheelState& wheel(int index) const { return wheels_[index]; }
  /// The wheel friction coefficient at a floor point (regions, later ones win).
  double MuAt(double x_m, double y_m) const;
  /// Teleports the robot (a person places it): pose set, chassis and wheel spin stopped.
  void Teleport(core::Pose2 pose);
  double step_s() const { return step_s_; }

 private:
  struct Impl;  // Box2D objects and the micro-slip streams
  std::unique_ptr<Impl> impl_;
  RobotConfig config_;
  double step_s_;
  double inertia_wheel_;  // wheel + reflected rotor, kg m^2
  std::array<WheelState, 2> wheels_{};
  std::array<double, 2> micro_slip_{};  // relative effective-radius error per wheel
  double slip_phi_ = 0.0;               // Gauss-Markov factor exp(-dt / tau)
  double slip_step_sigma_ = 0.0;        // its driving noise per step
  double heading_unwrapped_ = 0.0;
  float last_box2d_angle_ = 0.0f;
};

}  // namespace navcal::sim
