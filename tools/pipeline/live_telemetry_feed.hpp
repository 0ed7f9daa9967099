#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/telemetry/telemetry_source.hpp"

namespace navcal::tools {

class TelemetryFeed {
 public:
  virtual ~TelemetryFeed() = default;
  /// Appends the lines that have arrived by `now_s` (frame time on the recording's clock).
  virtual void Poll(double now_s, std::vector<core::ReceivedLine>& out) = 0;
  /// Called once with the first frame's time: sets up the replay schedule of a file.
  virtual void Start(double /*first_frame_t_s*/, std::optional<double> /*recorded_first_frame_t_s*/) {}
  /// Everything left (end of a file replayed at full speed).
  virtual void Rest(std::vector<core::ReceivedLine>& /*out*/) {}
  virtual bool live() const = 0;
};

/// A telemetry.log file (`host_clock`: paced from the first frame and stamped with the host clock,
/// else on the recording's clock), or a serial/UDP link read on a thread of its own.
std::unique_ptr<TelemetryFeed> OpenTelemetryFeed(const std::string& uri, bool is_file, bool host_clock);

/// Several feeds as one (a link per robot): what each poll brings of every feed, ordered by
/// arrival time (stable: a feed's own order is kept for equal times). One feed is returned as is.
std::unique_ptr<TelemetryFeed> MergeTelemetryFeeds(std::vector<std::unique_ptr<TelemetryFeed>> feeds);

/// Times as recordings store them (6 decimals), so that the in-memory analysis and `navcal
/// evaluate` on the written recording see the same numbers.
double Microseconds(double t_s);

}  // namespace navcal::tools
