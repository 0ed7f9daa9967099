#include "sim/robot/imu.hpp"

#include <algorithm>
#include <cmath>

namespace navcal::sim {

NoisyAxis::NoisyAxis(const ImuAxisConfig& config, double period_s, std::uint64_t master_seed,
                     std::string_view stream_name)
    : config_(config), random_(master_seed, stream_name) {
  bias_ = random_.Normal(0.0, config.bias_sigma);
  scale_ = random_.Normal(0.0, config.scale_sigma);
  phi_ = std::exp(-period_s / config.bias_tau_s);
  drift_step_sigma_ = config.bias_drift_sigma * std::sqrt(1.0 - phi_ * phi_);
  drift_ = random_.Normal(0.0, config.bias_drift_sigma);  // start in the stationary distribution
  white_sigma_ = config.noise_density / std::sqrt(period_s);
}

double NoisyAxis::Sample(double truth) {
  drift_ = phi_ * drift_ + drift_step_sigma_ * random_.Normal();
  double out = (1.0 + scale_) * truth + bias_ + drift_ + white_sigma_ * random_.Normal();
  out = std::clamp(out, -config_.saturation, config_.saturation);
  if (config_.resolution > 0.0) out = std::round(out / config_.resolution) * config_.resolution;
  return out;
}

Imu::Imu(const ImuConfig& config, std::uint64_t master_seed)
    : period_s_(1.0 / config.rate_hz),
      gyro_z_(config.gyro, period_s_, master_seed, "imu.gyro_z"),
      accel_x_(config.accel, period_s_, master_seed, "imu.accel_x"),
      accel_y_(config.accel, period_s_, master_seed, "imu.accel_y") {}

ImuSample Imu::Sample(double gyro_z_rad_s, double accel_x_m_s2, double accel_y_m_s2) {
  return {gyro_z_.Sample(gyro_z_rad_s), accel_x_.Sample(accel_x_m_s2), accel_y_.Sample(accel_y_m_s2)};
}

}  // namespace navcal::sim
