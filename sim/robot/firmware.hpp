#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/base/pose2.hpp"
#include "core/telemetry/telemetry_protocol.hpp"
#include "sim/robot/imu.hpp"
#include "sim/robot/robot_config.hpp"

namespace navcal::sim {

/// The robot's clock against the host's: robot = (host + offset) (1 + drift_ppm 1e-6).
class RobotClock {
 public:
  explicit RobotClock(const ClockConfig& config) : config_(config) {}
  /// Robot clock reading at a host time, seconds.
  double RobotTime(double host_time_s) const {
    return (host_time_s + config_.offset_s) * (1.0 + config_.drift_ppm * 1e-6);
  }
  /// Host time at which the robot clock reads `robot_time_s`, seconds.
  double HostTime(double robot_time_s) const {
    return robot_time_s / (1.0 + config_.drift_ppm * 1e-6) - config_.offset_s;
  }

 private:
  ClockConfig config_;
};

/// A PID speed loop for one wheel with feed-forward and anti-windup (conditional integration:
/// the integrator stops while the output is saturated in the direction the error pushes).
class SpeedPid {
 public:
  SpeedPid(const PidConfig& config, double voltage_limit_v) : config_(config), limit_v_(voltage_limit_v) {}
  /// One control period: set and measured wheel speed (rad/s) -> motor voltage (V).
  double Update(double set_rad_s, double measured_rad_s, double period_s);
  void Reset();
  double integral() const { return integral_; }

 private:
  PidConfig config_;
  double limit_v_;
  double integral_ = 0.0;
  double last_error_ = 0.0;
};

/// What runs on the robot: encoder reading, PID speed loops at the control rate, odometry from
/// counts with the NOMINAL wheel radius and track, IMU averaging, telemetry samples.
class Firmware {
 public:
  explicit Firmware(const RobotConfig& config);

  /// The motion command of the driver: linear (m/s) and angular (rad/s) speed; ramped inside.
  void SetCommand(double v_m_s, double omega_rad_s);
  /// One control period at robot time `robot_time_s` with the encoder counters; returns the
  /// motor voltages (left, right), volts.
  std::array<double, 2> ControlStep(std::int64_t counts_left, std::int64_t counts_right);
  /// Integrates odometry up to these counter values (called at every counter read).
  void UpdateOdometry(std::int64_t counts_left, std::int64_t counts_right);
  /// One IMU sample arrived.
  void OnImu(const ImuSample& sample);
  /// A telemetry sample stamped `robot_time_s`, after reading the counters; seq increments.
  core::TelemetrySample MakeTelemetry(double robot_time_s, std::int64_t counts_left, std::int64_t counts_right);
  /// Zeroes the odometry pose (the odometry frame becomes the current pose); counts keep running.
  void ResetOdometry();

  /// The odometry pose in the odometry frame (full precision), metres/radians (unwrapped heading).
  const core::Pose2& odometry() const { return odometry_; }
  double control_period_s() const { return period_s_; }
  /// The ramped command (v m/s, omega rad/s) the loops follow now.
  std::array<double, 2> ramped_command() const { return {v_ramped_, omega_ramped_}; }

 private:
  RobotConfig config_;
  double period_s_;
  double rad_per_count_;
  std::array<SpeedPid, 2> pid_;
  double v_target_ = 0.0, omega_target_ = 0.0;
  double v_ramped_ = 0.0, omega_ramped_ = 0.0;
  std::array<std::vector<std::int64_t>, 2> history_;  // ring buffers of counts, speed_window + 1
  std::size_t history_pos_ = 0;
  std::size_t history_fill_ = 0;
  std::array<std::int64_t, 2> odom_counts_{};
  bool odom_started_ = false;
  core::Pose2 odometry_;
  ImuSample imu_sum_{};
  ImuSample imu_last_{};
  int imu_count_ = 0;
  std::uint32_t seq_ = 0;
};

}  // namespace navcal::sim
