#pragma once

#include <cstdint>

namespace navcal::core {

/// The ranges of physical sense for every number a user gives (docs/reliability.md). A value
/// beyond them is bad input (exit 2 naming the line and field), never a figure: a 1e308 mm
/// reference point would otherwise pass as finite and turn the fit's RMS into inf.
struct InputLimits {
  /// Floor coordinates (reference table, trajectories, calibration outputs), |value| <= this, mm:
  /// 1 km, far beyond any camera's field.
  static constexpr double kFloorMm = 1e6;
  /// Image coordinates and sizes, |value| <= this, pixels (a 100-megapixel sensor is 12,000 wide).
  static constexpr double kPixel = 1e5;
  /// Times (host and robot clocks), |value| <= this, seconds: 317 years, so epoch seconds fit.
  static constexpr double kTimeS = 1e10;
  /// Frame indices and pixel counts, 0..this (a frame a millisecond for 31 years).
  static constexpr std::int64_t kCount = 1'000'000'000'000;
};

}  // namespace navcal::core
