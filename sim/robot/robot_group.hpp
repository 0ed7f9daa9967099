#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/base/pose2.hpp"
#include "core/telemetry/telemetry_source.hpp"
#include "sim/robot/radio.hpp"
#include "sim/robot/robot_config.hpp"
#include "sim/robot/robot_simulation.hpp"
#include "sim/robot/world.hpp"

namespace navcal::sim {

/// One robot of a group as it starts: its configuration and its axle-midpoint pose on the floor.
struct GroupRobot {
  RobotConfig config;
  core::Pose2 start_in_floor;
};

/// Several robots on one floor: their chassis in one Box2D world (robots that touch collide),
/// each with its own firmware, IMU, clock, encoders and noise streams (robot k's from
/// RobotSeed(master_seed, k): robot 0 keeps the streams a robot alone has), and either one radio
/// link each or one shared link. A group of one robot gives exactly what a RobotSimulation alone
/// gives.
class RobotGroup {
 public:
  /// The floor (field, walls) is robots[0]'s; every robot must have the same step_s. With
  /// `shared_link`, all lines go through one RadioLink with robots[0]'s radio settings and its
  /// streams (lines interleave and queue behind each other at its baud rate).
  /// Throws core::InputError when `robots` is empty or the steps differ.
  RobotGroup(const std::vector<GroupRobot>& robots, std::uint64_t master_seed, bool shared_link);
  ~RobotGroup();
  RobotGroup(const RobotGroup&) = delete;
  RobotGroup& operator=(const RobotGroup&) = delete;

  /// One physics step for all: every robot's drive train, ONE Box2D step, every robot's
  /// post-step bookkeeping (firmware, IMU, telemetry), in robot order.
  void Step();
  /// Host time, seconds (the same for every robot).
  double time_s() const { return robots_.front()->time_s(); }
  int size() const { return static_cast<int>(robots_.size()); }
  RobotSimulation& robot(int index) { return *robots_[static_cast<std::size_t>(index)]; }
  const RobotSimulation& robot(int index) const { return *robots_[static_cast<std::size_t>(index)]; }
  /// Every robot's lines that have reached the host so far, as one stream ordered by arrival time
  /// (robot order between equal times); the robot id is in each line.
  std::vector<core::ReceivedLine> TakeArrivedLines();
  /// The shared link's counters, if the group has one.
  std::optional<RadioStats> shared_radio_stats() const;
  bool shared_link() const { return shared_radio_ != nullptr; }

 private:
  // Declared in this order so that the robots leave the floor and the link before these go.
  std::unique_ptr<PhysicsSpace> space_;
  std::unique_ptr<RadioLink> shared_radio_;
  std::vector<std::unique_ptr<RobotSimulation>> robots_;
  double step_s_ = 0.001;
};

}  // namespace navcal::sim
