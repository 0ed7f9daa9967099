#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace navcal::core {

/// One telemetry sample as the robot sends it (protocol version 1, docs/telemetry.md).
/// Integer fields in fixed units so that a microcontroller needs no floating-point printf.
struct TelemetrySample {
  int robot_id = 1;                ///< 0..999
  std::uint32_t seq = 0;           ///< sequence number, +1 per line, wraps at 2^32
  std::int64_t robot_time_us = 0;  ///< robot clock, microseconds since its boot
  std::int64_t enc_left = 0;       ///< cumulative encoder counts, left wheel
  std::int64_t enc_right = 0;      ///< cumulative encoder counts, right wheel
  std::int64_t x_um = 0;           ///< odometry x in the odometry frame, micrometres
  std::int64_t y_um = 0;           ///< odometry y, micrometres
  std::int64_t theta_urad = 0;     ///< odometry heading, microradians
  std::int64_t gyro_z_urad_s = 0;  ///< gyro z rate, microradians per second
  std::int64_t accel_x_mm_s2 = 0;  ///< accelerometer x (robot frame), mm/s^2
  std::int64_t accel_y_mm_s2 = 0;  ///< accelerometer y (robot frame), mm/s^2
  bool operator==(const TelemetrySample&) const = default;
};

/// Why a received line was refused.
enum class LineError { kNone, kLength, kSyntax, kChecksum, kVersion, kRobotId, kRange };
const char* LineErrorName(LineError error);

/// The longest line the protocol allows, without the line end.
inline constexpr std::size_t kMaxTelemetryLineLength = 200;
inline constexpr int kTelemetryProtocolVersion = 1;

/// The ranges of physical sense of a sample's fields (docs/reliability.md); a line beyond them is
/// refused as kRange. They keep every later sum and difference of counts far from overflow.
struct TelemetryLimits {
  static constexpr std::int64_t kRobotTimeUs = 10'000'000'000'000'000;   ///< 0..this: 317 years
  static constexpr std::int64_t kEncoderCounts = 1'000'000'000'000'000;  ///< |counts|
  static constexpr std::int64_t kPositionUm = 1'000'000'000;             ///< |x|, |y|: 1 km
  static constexpr std::int64_t kHeadingUrad = 10'000'000'000'000;       ///< |theta|: 1.6 million turns
  static constexpr std::int64_t kGyroUradS = 100'000'000;                ///< |gyro z|: 100 rad/s
  static constexpr std::int64_t kAccelMmS2 = 1'000'000;                  ///< |accel|: about 100 g
};

/// Formats "$NAV,1,<id>,<seq>,<t_us>,<encL>,<encR>,<x_um>,<y_um>,<th_urad>,<gz_urad_s>,<ax>,<ay>*HH"
/// (no line end); HH is the XOR of the bytes between '$' and '*', two upper-case hex digits.
std::string FormatTelemetryLine(const TelemetrySample& sample);

/// Result of parsing one line: the sample, or the reason it was refused.
struct ParsedLine {
  std::optional<TelemetrySample> sample;
  LineError error = LineError::kNone;
};
/// Parses one line (a trailing CR or LF is ignored). Never throws.
ParsedLine ParseTelemetryLine(std::string_view line);

}  // namespace navcal::core
