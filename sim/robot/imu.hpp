#pragma once

#include <cstdint>
#include <string_view>

#include "sim/base/random.hpp"
#include "sim/robot/robot_config.hpp"

namespace navcal::sim {

/// One sensor axis with Gazebo-style noise, sampled at a fixed period:
///   out = Quantise(Saturate((1 + scale) * truth + bias + drift_k + white_k))
/// bias ~ N(0, bias_sigma) once per run, scale ~ N(0, scale_sigma) once per run,
/// drift_k = phi drift_{k-1} + bias_drift_sigma sqrt(1 - phi^2) n_k with phi = exp(-dt / tau),
/// white_k = noise_density / sqrt(dt) n_k.
class NoisyAxis {
 public:
  NoisyAxis(const ImuAxisConfig& config, double period_s, std::uint64_t master_seed, std::string_view stream_name);

  /// One sample for the true value (its unit is the config's unit).
  double Sample(double truth);
  double bias() const { return bias_; }
  double scale() const { return scale_; }

 private:
  ImuAxisConfig config_;
  RandomStream random_;
  double bias_ = 0.0;
  double scale_ = 0.0;
  double drift_ = 0.0;
  double phi_ = 0.0;
  double drift_step_sigma_ = 0.0;
  double white_sigma_ = 0.0;
};

/// What the IMU reports for one sample (robot frame).
struct ImuSample {
  double gyro_z_rad_s = 0.0;  ///< rad/s
  double accel_x_m_s2 = 0.0;  ///< m/s^2, forward
  double accel_y_m_s2 = 0.0;  ///< m/s^2, left
};

/// The planar IMU: gyro z and accelerometer x, y, each axis with its own random stream
/// ("imu.gyro_z", "imu.accel_x", "imu.accel_y").
class Imu {
 public:
  Imu(const ImuConfig& config, std::uint64_t master_seed);

  /// One sample for the true angular rate (rad/s) and specific force in the robot frame (m/s^2).
  ImuSample Sample(double gyro_z_rad_s, double accel_x_m_s2, double accel_y_m_s2);
  double period_s() const { return period_s_; }

 private:
  double period_s_;
  NoisyAxis gyro_z_;
  NoisyAxis accel_x_;
  NoisyAxis accel_y_;
};

}  // namespace navcal::sim
