#include "sim/robot/firmware.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace navcal::sim {
namespace {

double Ramp(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

std::int64_t Round(double x) { return static_cast<std::int64_t>(std::llround(x)); }

}  // namespace

double SpeedPid::Update(double set_rad_s, double measured_rad_s, double period_s) {
  const double error = set_rad_s - measured_rad_s;
  const double derivative = (error - last_error_) / period_s;
  last_error_ = error;
  const double base = config_.feedforward_v_s_per_rad * set_rad_s + config_.kp_v_s_per_rad * error +
                      config_.kd_v_s2_per_rad * derivative;
  const double trial_integral = integral_ + error * period_s;
  const double trial = base + config_.ki_v_per_rad * trial_integral;
  // Conditional integration: keep integrating unless saturated and the error pushes further out.
  const bool saturated_high = trial > limit_v_ && error > 0.0;
  const bool saturated_low = trial < -limit_v_ && error < 0.0;
  if (!saturated_high && !saturated_low) integral_ = trial_integral;
  return std::clamp(base + config_.ki_v_per_rad * integral_, -limit_v_, limit_v_);
}

void SpeedPid::Reset() {
  integral_ = 0.0;
  last_error_ = 0.0;
}

Firmware::Firmware(const RobotConfig& config)
    : config_(config),
      period_s_(1.0 / config.pid.rate_hz),
      rad_per_count_(2.0 * std::numbers::pi / config.encoder.counts_per_rev),
      pid_{SpeedPid(config.pid, config.motor.voltage_limit_v), SpeedPid(config.pid, config.motor.voltage_limit_v)} {
  for (auto& h : history_) h.assign(static_cast<std::size_t>(config.pid.speed_window) + 1, 0);
}

void Firmware::SetCommand(double v_m_s, double omega_rad_s) {
  v_target_ = v_m_s;
  omega_target_ = omega_rad_s;
}

std::array<double, 2> Firmware::ControlStep(std::int64_t counts_left, std::int64_t counts_right) {
  UpdateOdometry(counts_left, counts_right);
  const std::size_t n = history_[0].size();
  history_[0][history_pos_] = counts_left;
  history_[1][history_pos_] = counts_right;
  const std::size_t oldest = (history_pos_ + 1) % n;
  history_pos_ = oldest;
  history_fill_ = std::min(history_fill_ + 1, n);

  v_ramped_ = Ramp(v_ramped_, v_target_, config_.pid.max_accel_m_s2 * period_s_);
  omega_ramped_ = Ramp(omega_ramped_, omega_target_, config_.pid.max_angular_accel_rad_s2 * period_s_);
  // Differential drive with the nominal parameters: w_L,R = (v -+ omega b / 2) / r.
  const double r = config_.wheels.radius_m, b = config_.wheels.track_m;
  const std::array<double, 2> set{(v_ramped_ - omega_ramped_ * b / 2.0) / r, (v_ramped_ + omega_ramped_ * b / 2.0) / r};
  const std::array<std::int64_t, 2> now{counts_left, counts_right};

  std::array<double, 2> volts{};
  const bool stopped = v_target_ == 0.0 && omega_target_ == 0.0 && v_ramped_ == 0.0 && omega_ramped_ == 0.0;
  for (int i = 0; i < 2; ++i) {
    if (stopped) {
      // Standing still: loops reset, windings shorted (0 V), so the robot does not creep.
      pid_[i].Reset();
      volts[i] = 0.0;
      continue;
    }
    double measured = 0.0;
    if (history_fill_ == n) {
      measured =
          static_cast<double>(now[i] - history_[i][oldest]) * rad_per_count_ / (static_cast<double>(n - 1) * period_s_);
    }
    volts[i] = pid_[i].Update(set[i], measured, period_s_);
  }
  return volts;
}

// Odometry from the count increments with the nominal parameters (midpoint integration):
// d_L,R = dc_L,R 2 pi r / cpr, ds = (d_L + d_R) / 2, dtheta = (d_R - d_L) / b.
void Firmware::UpdateOdometry(std::int64_t counts_left, std::int64_t counts_right) {
  if (!odom_started_) {
    odom_counts_ = {counts_left, counts_right};
    odom_started_ = true;
    return;
  }
  const double r = config_.wheels.radius_m, b = config_.wheels.track_m;
  const double d_left = static_cast<double>(counts_left - odom_counts_[0]) * rad_per_count_ * r;
  const double d_right = static_cast<double>(counts_right - odom_counts_[1]) * rad_per_count_ * r;
  odom_counts_ = {counts_left, counts_right};
  const double ds = (d_left + d_right) / 2.0, dtheta = (d_right - d_left) / b;
  const double mid = odometry_.theta_rad + dtheta / 2.0;
  odometry_.x_m += ds * std::cos(mid);
  odometry_.y_m += ds * std::sin(mid);
  odometry_.theta_rad += dtheta;
}

void Firmware::OnImu(const ImuSample& sample) {
  imu_sum_.gyro_z_rad_s += sample.gyro_z_rad_s;
  imu_sum_.accel_x_m_s2 += sample.accel_x_m_s2;
  imu_sum_.accel_y_m_s2 += sample.accel_y_m_s2;
  imu_last_ = sample;
  ++imu_count_;
}

void Firmware::ResetOdometry() { odometry_ = {}; }

core::TelemetrySample Firmware::MakeTelemetry(double robot_time_s, std::int64_t counts_left,
                                              std::int64_t counts_right) {
  UpdateOdometry(counts_left, counts_right);
  // The IMU values are the mean of the samples since the previous line (the last one if none).
  ImuSample imu = imu_last_;
  if (imu_count_ > 0) {
    imu = {imu_sum_.gyro_z_rad_s / imu_count_, imu_sum_.accel_x_m_s2 / imu_count_, imu_sum_.accel_y_m_s2 / imu_count_};
  }
  imu_sum_ = {};
  imu_count_ = 0;
  core::TelemetrySample s;
  s.robot_id = config_.telemetry.robot_id;
  s.seq = seq_++;
  s.robot_time_us = Round(robot_time_s * 1e6);
  s.enc_left = counts_left;
  s.enc_right = counts_right;
  s.x_um = Round(odometry_.x_m * 1e6);
  s.y_um = Round(odometry_.y_m * 1e6);
  s.theta_urad = Round(core::WrapAngle(odometry_.theta_rad) * 1e6);
  s.gyro_z_urad_s = Round(imu.gyro_z_rad_s * 1e6);
  s.accel_x_mm_s2 = Round(imu.accel_x_m_s2 * 1e3);
  s.accel_y_mm_s2 = Round(imu.accel_y_m_s2 * 1e3);
  return s;
}

}  // namespace navcal::sim
