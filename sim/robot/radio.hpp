#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "core/telemetry/telemetry_source.hpp"
#include "sim/base/random.hpp"
#include "sim/robot/robot_config.hpp"

namespace navcal::sim {

/// Counters of what happened on the link.
struct RadioStats {
  std::uint64_t sent = 0;        ///< lines handed to the radio
  std::uint64_t lost = 0;        ///< lines lost in the air
  std::uint64_t overflowed = 0;  ///< lines dropped because the transmit buffer was full
  std::uint64_t corrupted = 0;   ///< lines delivered with a replaced byte
  std::uint64_t delivered = 0;   ///< lines that reached the host (corrupted or not)
};

/// A serial radio link: lines queue behind each other at the baud rate (10 bits per byte with the
/// CR LF), then arrive after latency + |N(0, jitter)|, in order. A line may be lost or have one
/// byte replaced by another printable character. Streams: "radio.loss", "radio.corrupt",
/// "radio.jitter".
class RadioLink {
 public:
  RadioLink(const RadioConfig& config, std::uint64_t master_seed);

  /// The robot hands a line (without line end) to the radio at host time `host_time_s`.
  void Send(const std::string& line, double host_time_s);
  /// Lines that have arrived at the host by `host_time_s`, oldest first, each with its arrival time.
  std::vector<core::ReceivedLine> TakeArrived(double host_time_s);
  const RadioStats& stats() const { return stats_; }

 private:
  RadioConfig config_;
  RandomStream loss_;
  RandomStream corrupt_;
  RandomStream jitter_;
  double link_free_s_ = 0.0;     // when the transmitter finishes the queued bytes
  double last_arrival_s_ = 0.0;  // keeps the arrival order of a serial link
  std::deque<core::ReceivedLine> in_flight_;
  RadioStats stats_;
};

}  // namespace navcal::sim
