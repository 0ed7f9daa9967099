#include "core/telemetry/telemetry_protocol.hpp"

#include <array>
#include <charconv>
#include <cstdio>

namespace navcal::core {
namespace {

unsigned Checksum(std::string_view body) {
  unsigned sum = 0;
  for (char c : body) sum ^= static_cast<unsigned char>(c);
  return sum;
}

bool ParseInt(std::string_view text, std::int64_t& out) {
  if (text.empty()) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size();
}

int HexDigit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

const char* LineErrorName(LineError error) {
  switch (error) {
    case LineError::kNone:
      return "ok";
    case LineError::kLength:
      return "length";
    case LineError::kSyntax:
      return "syntax";
    case LineError::kChecksum:
      return "checksum";
    case LineError::kVersion:
      return "version";
    case LineError::kRobotId:
      return "robot_id";
    case LineError::kRange:
      return "range";
  }
  return "unknown";
}

std::string FormatTelemetryLine(const TelemetrySample& s) {
  std::array<char, 256> body{};
  const int n = std::snprintf(body.data(), body.size(), "NAV,%d,%d,%u,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld,%lld",
                              kTelemetryProtocolVersion, s.robot_id, s.seq, static_cast<long long>(s.robot_time_us),
                              static_cast<long long>(s.enc_left), static_cast<long long>(s.enc_right),
                              static_cast<long long>(s.x_um), static_cast<long long>(s.y_um),
                              static_cast<long long>(s.theta_urad), static_cast<long long>(s.gyro_z_urad_s),
                              static_cast<long long>(s.accel_x_mm_s2), static_cast<long long>(s.accel_y_mm_s2));
  const std::string_view text(body.data(), static_cast<std::size_t>(n));
  std::array<char, 4> tail{};
  std::snprintf(tail.data(), tail.size(), "%02X", Checksum(text));
  return "$" + std::string(text) + "*" + tail.data();
}

ParsedLine ParseTelemetryLine(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  if (line.size() > kMaxTelemetryLineLength) return {std::nullopt, LineError::kLength};
  if (line.size() < 8 || line.front() != '$' || line[line.size() - 3] != '*') return {std::nullopt, LineError::kSyntax};
  const std::string_view body = line.substr(1, line.size() - 4);
  const int hi = HexDigit(line[line.size() - 2]), lo = HexDigit(line[line.size() - 1]);
  if (hi < 0 || lo < 0) return {std::nullopt, LineError::kSyntax};
  if (static_cast<unsigned>(hi * 16 + lo) != Checksum(body)) return {std::nullopt, LineError::kChecksum};

  std::array<std::string_view, 13> fields{};
  std::size_t count = 0, start = 0;
  for (std::size_t i = 0; i <= body.size(); ++i) {
    if (i == body.size() || body[i] == ',') {
      if (count == fields.size()) return {std::nullopt, LineError::kSyntax};
      fields[count++] = body.substr(start, i - start);
      start = i + 1;
    }
  }
  if (fields[0] != "NAV") return {std::nullopt, LineError::kSyntax};
  std::int64_t version = 0;
  if (count < 2 || !ParseInt(fields[1], version)) return {std::nullopt, LineError::kSyntax};
  if (version != kTelemetryProtocolVersion) return {std::nullopt, LineError::kVersion};
  if (count != 13) return {std::nullopt, LineError::kSyntax};
  std::array<std::int64_t, 11> v{};
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!ParseInt(fields[i + 2], v[i])) return {std::nullopt, LineError::kSyntax};
  }
  if (v[0] < 0 || v[0] > 999) return {std::nullopt, LineError::kRobotId};
  if (v[1] < 0 || v[1] > 0xFFFFFFFFLL) return {std::nullopt, LineError::kSyntax};
  using L = TelemetryLimits;
  const auto within = [](std::int64_t value, std::int64_t limit) { return value >= -limit && value <= limit; };
  if (v[2] < 0 || v[2] > L::kRobotTimeUs || !within(v[3], L::kEncoderCounts) || !within(v[4], L::kEncoderCounts) ||
      !within(v[5], L::kPositionUm) || !within(v[6], L::kPositionUm) || !within(v[7], L::kHeadingUrad) ||
      !within(v[8], L::kGyroUradS) || !within(v[9], L::kAccelMmS2) || !within(v[10], L::kAccelMmS2)) {
    return {std::nullopt, LineError::kRange};
  }
  TelemetrySample s;
  s.robot_id = static_cast<int>(v[0]);
  s.seq = static_cast<std::uint32_t>(v[1]);
  s.robot_time_us = v[2];
  s.enc_left = v[3];
  s.enc_right = v[4];
  s.x_um = v[5];
  s.y_um = v[6];
  s.theta_urad = v[7];
  s.gyro_z_urad_s = v[8];
  s.accel_x_mm_s2 = v[9];
  s.accel_y_mm_s2 = v[10];
  return {s, LineError::kNone};
}

}  // namespace navcal::core
