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

/// The floor every robot drives on: one Box2D world (zero gravity, fixed step) with the walls
/// around the field (floor.walls), shared by the Worlds attached to it so that robots that touch
/// collide. A step of several robots: each World::ApplyDriveTrain, then ONE Step, then each
/// World::FinishStep.
class PhysicsSpace {
 public:
  explicit PhysicsSpace(const FloorConfig& floor);
  ~PhysicsSpace();
  PhysicsSpace(const PhysicsSpace&) = delete;
  PhysicsSpace& operator=(const PhysicsSpace&) = delete;

  /// One Box2D step of `step_s` seconds for every chassis: integration, contacts, walls.
  void Step(double step_s);

 private:
  friend class World;
  struct Impl;  // the b2World and the ground body with the walls
  std::unique_ptr<Impl> impl_;
};

/// One robot's chassis and drive train on the floor: a Box2D body driven by traction impulses at
/// the two wheel contact points. Box2D stays inside world.cpp. Index 0 is the left wheel, 1 the
/// right.
class World {
 public:
  /// A robot alone on its own floor (a PhysicsSpace of config.floor owned by this World).
  /// `start` is the axle-midpoint pose in the floor frame; `master_seed` feeds the micro-slip
  /// streams ("floor.micro_slip_left", "floor.micro_slip_right").
  World(const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start);
  /// A robot of a group: its chassis in `space`, which must outlive it and is stepped by the group.
  World(PhysicsSpace& space, const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Advances one fixed step of `step_s` with the given torques on the wheel shafts (N m):
  /// wheel spin, traction limited by mu N, lateral grip, casters, walls. Alone on its floor only:
  /// ApplyDriveTrain, the space's Step, FinishStep.
  void Step(const std::array<double, 2>& wheel_torque_nm);
  /// The first part of a step: wheel spin and the traction, lateral grip and caster impulses.
  void ApplyDriveTrain(const std::array<double, 2>& wheel_torque_nm);
  /// The last part, after the space stepped: wheel angles, contact travel, unwrapped heading.
  void FinishStep();
  PhysicsSpace& space() { return *space_; }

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
  World(std::unique_ptr<PhysicsSpace> own_space, PhysicsSpace* space, const RobotConfig& config,
        std::uint64_t master_seed, core::Pose2 start);

  struct Impl;  // the chassis body, the micro-slip streams, the contact points before the step
  std::unique_ptr<PhysicsSpace> own_space_;  // alone on its floor; null in a group
  PhysicsSpace* space_;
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
