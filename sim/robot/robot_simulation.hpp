#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "core/base/pose2.hpp"
#include "core/evaluation/alignment.hpp"
#include "core/evaluation/drift.hpp"
#include "core/telemetry/telemetry_protocol.hpp"
#include "core/telemetry/telemetry_source.hpp"
#include "sim/robot/drivers.hpp"
#include "sim/robot/encoder.hpp"
#include "sim/robot/firmware.hpp"
#include "sim/robot/imu.hpp"
#include "sim/robot/motor.hpp"
#include "sim/robot/radio.hpp"
#include "sim/robot/robot_config.hpp"
#include "sim/robot/world.hpp"

namespace navcal::sim {

/// Exact state at the instant the firmware stamped one telemetry line (whether or not the radio
/// delivered it): what truth metrics compare against.
struct TruthSample {
  std::uint32_t seq = 0;                    ///< the line's sequence number
  double host_time_s = 0.0;                 ///< host (simulation) time of the stamp, seconds
  std::int64_t robot_time_us = 0;           ///< the line's robot clock stamp, microseconds
  core::Pose2 true_pose;                    ///< exact axle-midpoint pose, floor frame
  core::Pose2 odometry_pose;                ///< the firmware's odometry (full precision), odometry frame
  core::Pose2 floor_from_odom;              ///< where the odometry frame lies in the floor (its start pose)
  double path_length_m = 0.0;               ///< true path length of the axle midpoint so far, metres
  std::array<double, 2> wheel_travel_m{};   ///< true ground travel of each contact point (left, right), metres
  std::array<double, 2> wheel_angle_rad{};  ///< true wheel spin angles (left, right), radians
  std::array<std::int64_t, 2> counts{};     ///< encoder counts in the line (left, right)
};

/// A point in the floor frame with its height, metres.
struct FloorPoint3 {
  double x_m = 0.0;
  double y_m = 0.0;
  double z_m = 0.0;  ///< height above the floor
};

/// The simulated robot as the experiment uses it: physics, drive train, firmware, IMU, radio and
/// a driver, advanced one fixed physics step at a time. Firmware events (control 100 Hz, IMU
/// 200 Hz, telemetry 50 Hz) run on the robot's drifting clock, at the physics step where that
/// clock passes them. Noise streams all derive from `master_seed`.
class RobotSimulation {
 public:
  RobotSimulation(const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start_in_floor);
  /// A robot of a group (sim/robot/robot_group.hpp): its chassis in `space`, which the group steps
  /// (BeginStep of every robot, the space's Step, EndStep of every robot); its lines go through
  /// `shared_radio` when given (one link for the group, whose owner takes the arrived lines), else
  /// through its own link. Both must outlive the robot.
  RobotSimulation(const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start_in_floor, PhysicsSpace& space,
                  RadioLink* shared_radio = nullptr);
  ~RobotSimulation();

  /// The driver that commands the robot from now on (nullptr: stand still).
  void SetDriver(std::unique_ptr<Driver> driver);
  /// One physics step (config.step_s, default 1 ms); firmware, IMU, radio advance inside. For a
  /// robot alone on its floor: BeginStep, the space's Step, EndStep.
  void Step();
  /// The part of a step before the Box2D step: motor torques and the drive-train impulses.
  void BeginStep();
  /// The part after it: time, path length, IMU, control and telemetry at their robot-clock ticks.
  void EndStep();
  /// Steps until time_s() has advanced by `duration_s` (or the driver is done, if `until_done`).
  void Run(double duration_s, bool until_done = false);

  /// True (host) simulation time, seconds.
  double time_s() const { return time_s_; }
  /// Axle-midpoint pose in the floor frame, metres/radians.
  core::Pose2 TruePose() const { return world_->AxlePose(); }
  /// Pose of the LED in the floor frame (heading of the robot), metres/radians.
  core::Pose2 TrueLedPose() const;
  /// Where the LED is in the floor frame, with its height above the floor (default 0.15 m).
  FloorPoint3 LedPositionInFloor() const;
  /// Lines that have reached the host so far (each with its host receive time), oldest first. On
  /// a shared link: every robot's lines (the group takes them from the link).
  std::vector<core::ReceivedLine> TakeArrivedLines();
  bool DriverDone() const { return !driver_ || driver_->Done(); }
  /// The point the driver holds the robot at, settled (calibration procedure), if any.
  std::optional<std::size_t> HoldingPoint() const;
  /// Teleports the robot (a person places it); its odometry keeps running, unaware.
  void PlaceAt(core::Pose2 pose_in_floor);
  /// The firmware zeroes its odometry: the odometry frame becomes the current true pose.
  void ResetOdometry();

  /// Exact state at each telemetry stamp so far (see TruthSample).
  const std::vector<TruthSample>& truth() const { return truth_; }
  /// The same, handed over and cleared.
  std::vector<TruthSample> TakeTruth();
  /// True path length of the axle midpoint, metres (teleports excluded).
  double path_length_m() const { return path_length_m_; }
  /// The link's counters (on a shared link: the whole link's).
  const RadioStats& radio_stats() const { return link_->stats(); }
  const Firmware& firmware() const { return firmware_; }
  const World& world() const { return *world_; }
  const RobotClock& clock() const { return clock_; }
  /// Current encoder counts (left, right).
  std::array<std::int64_t, 2> Counts() const;

 private:
  RobotSimulation(const RobotConfig& config, std::uint64_t master_seed, core::Pose2 start_in_floor, PhysicsSpace* space,
                  RadioLink* shared_radio);
  void SampleImu();
  void RunControl();
  void EmitTelemetry();

  RobotConfig config_;
  std::unique_ptr<World> world_;
  DcGearMotor motor_;
  QuadratureEncoder encoder_;
  Imu imu_;
  Firmware firmware_;
  RadioLink radio_;  // its own link
  RadioLink* link_;  // the link its lines go through: &radio_ or the group's shared one
  RobotClock clock_;
  std::unique_ptr<Driver> driver_;

  double time_s_ = 0.0;
  std::int64_t step_count_ = 0;
  std::array<double, 2> volts_{};
  double next_control_robot_s_ = 0.0;
  double next_imu_robot_s_ = 0.0;
  double next_telemetry_robot_s_ = 0.0;
  double imu_last_time_s_ = 0.0;
  double imu_last_heading_rad_ = 0.0;
  std::array<double, 3> imu_last_velocity_{};
  core::Pose2 floor_from_odom_;
  core::Pose2 last_pose_;
  double path_length_m_ = 0.0;
  std::vector<TruthSample> truth_;
};

/// The exact drift of odometry, by the one definition the camera-measured drift uses: the
/// odometry placed on the floor by core::AlignOdometry with `alignment` (the evaluation's: by
/// default the fit over the initial segment, which absorbs the drift of the first metres exactly
/// as it does for the camera; kKnownStart places it at the exact start pose), then
/// core::EvaluateDrift against the exact poses at the telemetry stamps (the same path chords,
/// slope through the origin, interval, error and heading figures). nullopt, with `why`, when
/// the samples cannot be aligned.
std::optional<core::DriftResult> ExactDrift(const std::vector<TruthSample>& truth, const core::DriftConfig& config = {},
                                            const core::AlignmentConfig& alignment = {}, std::string* why = nullptr);

}  // namespace navcal::sim
