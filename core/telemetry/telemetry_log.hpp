#pragma once

#include <cstdint>
#include <cstdio>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "core/telemetry/telemetry_protocol.hpp"
#include "core/telemetry/telemetry_source.hpp"

namespace navcal::core {

/// The longest line of a telemetry.log accepted: host time, a space and a (possibly oversized)
/// raw line, bytes.
inline constexpr std::size_t kMaxTelemetryLogLineLength = kMaxTelemetryLineLength + 64;

/// A checked sample with the host time of the line that carried it.
struct TimedSample {
  double host_time_s = 0.0;  ///< host clock when the line arrived, seconds
  TelemetrySample sample;
};

/// What happened to the received lines: the `telemetry` block of report.json.
struct TelemetryStats {
  std::int64_t lines = 0;       ///< every received line: good, bad and duplicate
  std::int64_t samples = 0;     ///< lines accepted as samples
  std::int64_t bad_lines = 0;   ///< lines refused (sum of bad_by_kind)
  std::int64_t duplicates = 0;  ///< good lines dropped because their robot had sent that seq already
  /// Refused lines per kind: "length", "syntax", "checksum", "version", "robot_id", "range" (all present).
  std::map<std::string, std::int64_t> bad_by_kind = {{"length", 0},  {"syntax", 0},   {"checksum", 0},
                                                     {"version", 0}, {"robot_id", 0}, {"range", 0}};
};

struct TelemetryCheckerConfig {
  /// Robot ids accepted; a line from any other id counts as a "robot_id" error. Empty: any id.
  std::vector<int> robot_ids;
  /// How many recent sequence numbers per robot are remembered to detect duplicates, lines.
  std::size_t duplicate_window = 1024;
};

/// Parses and checks received lines one at a time, counting every refusal by kind and dropping
/// repeated sequence numbers per robot id. The same checker serves live sources and log files,
/// so a recording read again gives the counts of the live run.
class TelemetryChecker {
 public:
  explicit TelemetryChecker(TelemetryCheckerConfig config = {});

  /// The sample the line carries, or nullopt for a bad or duplicate line (counted). Never throws
  /// except std::bad_alloc.
  std::optional<TimedSample> Accept(const ReceivedLine& line);
  /// Counts one line refused before parsing: no valid host time (kSyntax), an oversized log
  /// line (kLength).
  void CountRefusedLine(LineError error);

  const TelemetryStats& stats() const { return stats_; }

 private:
  void CountBad(LineError error);

  struct RecentSeqs {
    std::deque<std::uint32_t> order;
    std::unordered_set<std::uint32_t> seen;
  };
  TelemetryCheckerConfig config_;
  TelemetryStats stats_;
  std::unordered_map<int, RecentSeqs> recent_;
};

/// A telemetry.log read back: the accepted samples in arrival order and the counts.
struct TelemetryLog {
  std::vector<TimedSample> samples;
  TelemetryStats stats;
};

/// One telemetry.log line: "<host time in seconds, 6 decimals> <raw line>" (no line end). CR and
/// LF inside `raw` become '?' so that one received line stays one log line.
std::string FormatTelemetryLogLine(double host_time_s, std::string_view raw);
/// Splits one telemetry.log line (without its line end) into host time and raw line; nullopt when
/// the host time is missing, not a finite number, or not followed by a space.
std::optional<ReceivedLine> ParseTelemetryLogLine(std::string_view log_line);

/// Reads a recording's telemetry.log (docs/telemetry.md). Bad lines of any sort (garbage, NUL
/// bytes, 5000-byte lines, a truncated last line) are counted and skipped. Throws InputError only
/// if the file cannot be opened.
TelemetryLog ReadTelemetryLog(const std::string& path, const TelemetryCheckerConfig& config = {});
/// The same for the content of a telemetry.log held in memory.
TelemetryLog ParseTelemetryLog(std::string_view content, const TelemetryCheckerConfig& config = {});

struct TelemetryLogWriterConfig {
  /// Longest time received lines stay in memory before they are written to the file, seconds.
  /// 0 writes every line at once. A crash loses at most this much telemetry.
  double flush_interval_s = 0.5;
  /// Clock that schedules flushes, seconds; default: std::chrono::steady_clock.
  std::function<double()> clock;
};

/// Writes received lines to a recording's telemetry.log as they arrive. Lines are written to the
/// file (the kernel) at least every flush_interval_s while lines arrive; call FlushIfDue() from an
/// idle loop so that the last lines also reach the file when the link goes quiet.
class TelemetryLogWriter {
 public:
  /// Creates `path` (and its parent folders), replacing a file of an earlier recording there (as
  /// the recording's other files are: a second run into the same folder used to double its
  /// telemetry); throws std::runtime_error on failure.
  explicit TelemetryLogWriter(const std::string& path, TelemetryLogWriterConfig config = {});
  ~TelemetryLogWriter();
  TelemetryLogWriter(const TelemetryLogWriter&) = delete;
  TelemetryLogWriter& operator=(const TelemetryLogWriter&) = delete;

  /// Stamps and buffers one received line; writes the buffer out when a flush is due.
  void Append(const ReceivedLine& line);
  /// Writes the buffer out if flush_interval_s has passed since the last write.
  void FlushIfDue();
  /// Writes the buffer out now; throws std::runtime_error on an I/O failure.
  void Flush();

  std::int64_t lines_written() const { return lines_; }
  const std::string& path() const { return path_; }

 private:
  double Now() const;

  std::string path_;
  TelemetryLogWriterConfig config_;
  std::FILE* file_ = nullptr;
  std::string buffer_;
  double last_flush_s_ = 0.0;
  std::int64_t lines_ = 0;
};

}  // namespace navcal::core
