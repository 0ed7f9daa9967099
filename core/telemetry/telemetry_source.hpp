#pragma once

#include <chrono>
#include <optional>
#include <string>

namespace navcal::core {

/// One line as the host received it, before parsing.
struct ReceivedLine {
  double host_time_s = 0.0;  ///< host clock when the line arrived, seconds
  std::string text;          ///< the line without its line end
};

/// Where telemetry lines come from: serial port, UDP socket, file replay, simulated radio.
/// Parsing and checking happen after the source (core/telemetry/telemetry_protocol.hpp), so every source
/// is counted the same way.
class TelemetrySource {
 public:
  virtual ~TelemetrySource() = default;
  /// The next line, waiting at most `timeout`; nullopt on timeout. `finished()` tells the end.
  virtual std::optional<ReceivedLine> Next(std::chrono::milliseconds timeout) = 0;
  /// True once a finite source (a file) has no more lines.
  virtual bool finished() const = 0;
  virtual std::string Describe() const = 0;
};

}  // namespace navcal::core
