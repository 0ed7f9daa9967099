#include "core/telemetry/telemetry_protocol.hpp"

#include <gtest/gtest.h>

namespace navcal::core {
namespace {

TelemetrySample Example() {
  TelemetrySample s;
  s.robot_id = 7;
  s.seq = 4294967295u;
  s.robot_time_us = 123456789;
  s.enc_left = -1234;
  s.enc_right = 98765;
  s.x_um = -1500000;
  s.y_um = 250;
  s.theta_urad = -3141592;
  s.gyro_z_urad_s = 17453;
  s.accel_x_mm_s2 = -12;
  s.accel_y_mm_s2 = 9810;
  return s;
}

TEST(TelemetryProtocol, RoundTrips) {
  const std::string line = FormatTelemetryLine(Example());
  EXPECT_LE(line.size(), kMaxTelemetryLineLength);
  const ParsedLine parsed = ParseTelemetryLine(line + "\r\n");
  ASSERT_TRUE(parsed.sample) << LineErrorName(parsed.error);
  EXPECT_EQ(*parsed.sample, Example());
}

TEST(TelemetryProtocol, EveryFlippedBitIsRefused) {
  // An XOR checksum catches every single-bit error; a flip may also break the syntax first.
  const std::string line = FormatTelemetryLine(Example());
  for (std::size_t i = 0; i < line.size(); ++i) {
    for (int bit = 0; bit < 7; ++bit) {
      std::string bad = line;
      bad[i] = static_cast<char>(bad[i] ^ (1 << bit));
      if (bad[i] == '\n' || bad[i] == '\r') continue;  // a line end just shortens the line
      EXPECT_FALSE(ParseTelemetryLine(bad).sample) << "byte " << i << " bit " << bit << ": " << bad;
    }
  }
}

TEST(TelemetryProtocol, NamesTheReason) {
  EXPECT_EQ(ParseTelemetryLine("$NAV,1,2,3").error, LineError::kSyntax);
  EXPECT_EQ(ParseTelemetryLine(std::string(5000, '#')).error, LineError::kLength);
  std::string line = FormatTelemetryLine(Example());
  EXPECT_EQ(ParseTelemetryLine(line.substr(0, line.size() - 2) + "00").error, LineError::kChecksum);
  TelemetrySample s = Example();
  s.robot_id = 1000;
  EXPECT_EQ(ParseTelemetryLine(FormatTelemetryLine(s)).error, LineError::kRobotId);
}

TEST(TelemetryProtocol, RefusesValuesBeyondPhysicalSense) {
  // Each field one step beyond its limit (the firmware's own types could send them): refused as
  // "range", so that no sum of counts can overflow later. At the limit itself: accepted.
  using L = TelemetryLimits;
  const auto error_with = [](auto set) {
    TelemetrySample s;
    set(s);
    return ParseTelemetryLine(FormatTelemetryLine(s)).error;
  };
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.robot_time_us = -1; }), LineError::kRange);
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.robot_time_us = L::kRobotTimeUs + 1; }), LineError::kRange);
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.enc_left = INT64_MIN; }), LineError::kRange);
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.enc_right = L::kEncoderCounts + 1; }), LineError::kRange);
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.x_um = -L::kPositionUm - 1; }), LineError::kRange);
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.y_um = L::kPositionUm + 1; }), LineError::kRange);
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.theta_urad = L::kHeadingUrad + 1; }), LineError::kRange);
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.gyro_z_urad_s = L::kGyroUradS + 1; }), LineError::kRange);
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.accel_y_mm_s2 = -L::kAccelMmS2 - 1; }), LineError::kRange);
  EXPECT_EQ(error_with([](TelemetrySample& s) { s.x_um = L::kPositionUm; }), LineError::kNone);
  EXPECT_STREQ(LineErrorName(LineError::kRange), "range");
}

}  // namespace
}  // namespace navcal::core
