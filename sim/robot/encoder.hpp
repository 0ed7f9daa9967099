#pragma once

#include <cstdint>

#include "sim/robot/robot_config.hpp"

namespace navcal::sim {

/// A quadrature encoder on the wheel shaft: it sees the wheel's own spin, never the chassis, so
/// a slipping wheel keeps counting. Counts are floor(angle / (2 pi) * counts_per_rev).
class QuadratureEncoder {
 public:
  explicit QuadratureEncoder(const EncoderConfig& config);

  /// Cumulative counts for a cumulative wheel angle, radians (negative when turning backwards).
  std::int64_t Counts(double wheel_angle_rad) const;
  /// Wheel angle of one count, radians (2 pi / 200 by default).
  double RadPerCount() const { return rad_per_count_; }

 private:
  double rad_per_count_;
};

}  // namespace navcal::sim
