#include "sim/robot/encoder.hpp"

#include <cmath>
#include <numbers>

namespace navcal::sim {

QuadratureEncoder::QuadratureEncoder(const EncoderConfig& config)
    : rad_per_count_(2.0 * std::numbers::pi / config.counts_per_rev) {}

std::int64_t QuadratureEncoder::Counts(double wheel_angle_rad) const {
  return static_cast<std::int64_t>(std::floor(wheel_angle_rad / rad_per_count_));
}

}  // namespace navcal::sim
