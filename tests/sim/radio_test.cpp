#include "sim/robot/radio.hpp"

#include <gtest/gtest.h>

#include "core/telemetry/telemetry_protocol.hpp"

namespace navcal::sim {
namespace {

std::string Line(std::uint32_t seq) {
  core::TelemetrySample s;
  s.seq = seq;
  s.robot_time_us = 1000000 + 20000 * static_cast<std::int64_t>(seq);
  s.enc_left = -12345 + seq;
  s.x_um = 987654;
  s.theta_urad = -3141592;
  return core::FormatTelemetryLine(s);
}

TEST(Radio, CleanLinkDeliversEveryLineInOrderAfterItsDelay) {
  RadioConfig config;
  config.loss_probability = 0.0;
  config.corrupt_probability = 0.0;
  RadioLink radio(config, 1);
  for (std::uint32_t i = 0; i < 100; ++i) radio.Send(Line(i), 0.02 * i);
  const auto lines = radio.TakeArrived(10.0);
  ASSERT_EQ(lines.size(), 100u);
  for (std::uint32_t i = 0; i < 100; ++i) {
    EXPECT_EQ(lines[i].text, Line(i));
    const double transmit = static_cast<double>(Line(i).size() + 2) * 10.0 / config.baud;
    EXPECT_GE(lines[i].host_time_s, 0.02 * i + transmit + config.latency_s - 1e-12);
    if (i > 0) {
      EXPECT_GE(lines[i].host_time_s, lines[i - 1].host_time_s);
    }
    const auto parsed = core::ParseTelemetryLine(lines[i].text);
    ASSERT_TRUE(parsed.sample);
    EXPECT_EQ(parsed.sample->seq, i);
  }
}

TEST(Radio, CorruptedLinesAreRejectedByTheParser) {
  RadioConfig config;
  config.loss_probability = 0.0;
  config.corrupt_probability = 1.0;
  RadioLink radio(config, 2);
  for (std::uint32_t i = 0; i < 500; ++i) radio.Send(Line(i), 0.02 * i);
  const auto lines = radio.TakeArrived(100.0);
  ASSERT_EQ(lines.size(), 500u);
  EXPECT_EQ(radio.stats().corrupted, 500u);
  for (std::uint32_t i = 0; i < 500; ++i) {
    EXPECT_NE(lines[i].text, Line(i));
    EXPECT_FALSE(core::ParseTelemetryLine(lines[i].text).sample) << lines[i].text;
  }
}

TEST(Radio, LossRateAndBaudLimit) {
  RadioConfig config;
  config.loss_probability = 0.1;
  config.corrupt_probability = 0.0;
  RadioLink radio(config, 3);
  for (std::uint32_t i = 0; i < 2000; ++i) radio.Send(Line(i), 0.02 * i);
  const auto delivered = radio.TakeArrived(1000.0).size();
  // Binomial(2000, 0.1): mean 200 lost, sigma 13.4; 4 sigma either side.
  EXPECT_NEAR(2000.0 - static_cast<double>(delivered), 200.0, 54.0);

  RadioConfig slow;
  slow.baud = 9600.0;
  slow.loss_probability = 0.0;
  slow.corrupt_probability = 0.0;
  slow.jitter_s = 0.0;
  slow.buffer_bytes = 100000;
  RadioLink link(slow, 4);
  for (std::uint32_t i = 0; i < 50; ++i) link.Send(Line(i), 0.0);  // a burst
  const auto lines = link.TakeArrived(100.0);
  ASSERT_EQ(lines.size(), 50u);
  const double per_line = static_cast<double>(Line(0).size() + 2) * 10.0 / slow.baud;
  // Back to back at the baud rate (lines differ in length by a few bytes at most).
  EXPECT_NEAR(lines.back().host_time_s - lines.front().host_time_s, 49.0 * per_line, 49.0 * 5 * 10.0 / slow.baud);

  RadioConfig small = slow;
  small.buffer_bytes = 300;
  RadioLink full(small, 5);
  for (std::uint32_t i = 0; i < 50; ++i) full.Send(Line(i), 0.0);
  EXPECT_GT(full.stats().overflowed, 40u);  // only about three lines fit 300 bytes
}

}  // namespace
}  // namespace navcal::sim
