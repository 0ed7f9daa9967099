#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "core/telemetry/telemetry_source.hpp"

namespace navcal::tools {

/// A parsed telemetry address: `serial:PATH:BAUD`, `udp:[HOST:]PORT` or `file:PATH`.
struct TelemetryUri {
  enum class Kind { kSerial, kUdp, kFile };
  Kind kind = Kind::kFile;
  std::string path;                ///< serial device or telemetry.log (serial, file)
  unsigned baud = 0;               ///< serial speed, bits per second, e.g. 115200
  std::string host = "127.0.0.1";  ///< UDP address (bind address for a source, target for a sink)
  std::uint16_t port = 0;          ///< UDP port; 0 for a source picks a free one
  std::string text;                ///< the URI as given
};

/// Parses a telemetry URI; throws core::InputError "telemetry URI 'x': ..." naming what is wrong.
TelemetryUri ParseTelemetryUri(const std::string& uri);

/// Host clock for receive stamps: std::chrono::steady_clock in seconds.
double SteadyClockSeconds();

struct TelemetrySourceConfig {
  /// Host clock that stamps received lines, seconds. Default: SteadyClockSeconds.
  std::function<double()> host_clock;
  /// file: deliver lines at their recorded pace (host time differences) instead of at full speed.
  /// Either way a file line keeps its recorded host time.
  bool file_realtime = false;
  /// serial: time between attempts to reopen a device that disappeared, seconds.
  double serial_reopen_interval_s = 0.2;
  /// udp: the largest datagram accepted, bytes; a larger one counts as one "length" error.
  std::size_t max_datagram_bytes = 4096;
};

/// Opens a serial port, a UDP socket or a telemetry.log as a TelemetrySource. Lines longer than
/// the protocol allows are cut by a bounded core::LineAssembler and delivered as a text of 201
/// bytes, so that core::TelemetryChecker counts them as "length" errors. Throws core::InputError
/// for a malformed URI, a serial device or file that cannot be opened, or a UDP address that
/// cannot be bound.
std::unique_ptr<core::TelemetrySource> OpenTelemetrySource(const std::string& uri,
                                                           const TelemetrySourceConfig& config = {});

/// A UDP telemetry source; also tells the port it is bound to (for `udp:127.0.0.1:0`).
class UdpTelemetrySource : public core::TelemetrySource {
 public:
  UdpTelemetrySource(const TelemetryUri& uri, const TelemetrySourceConfig& config);
  ~UdpTelemetrySource() override;
  std::optional<core::ReceivedLine> Next(std::chrono::milliseconds timeout) override;
  bool finished() const override { return false; }
  std::string Describe() const override;
  std::uint16_t local_port() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A serial port (raw, 8N1, no flow control). When the device disappears (EIO, EOF, unplugged
/// USB adapter) it logs one line on stderr, retries every serial_reopen_interval_s and logs again
/// when the device is back; a partial line from before the loss is discarded.
class SerialTelemetrySource : public core::TelemetrySource {
 public:
  SerialTelemetrySource(const TelemetryUri& uri, const TelemetrySourceConfig& config);
  ~SerialTelemetrySource() override;
  std::optional<core::ReceivedLine> Next(std::chrono::milliseconds timeout) override;
  bool finished() const override { return false; }
  std::string Describe() const override;
  /// True while the device is open.
  bool connected() const;
  /// How many times the device was lost so far.
  int disconnects() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A recorded telemetry.log, replayed with its recorded host times. A log line without a valid
/// host time comes out as an empty line stamped with the previous host time, so that the checker
/// counts it as a "syntax" error exactly as core::ReadTelemetryLog does.
class FileTelemetrySource : public core::TelemetrySource {
 public:
  FileTelemetrySource(const TelemetryUri& uri, const TelemetrySourceConfig& config);
  ~FileTelemetrySource() override;
  std::optional<core::ReceivedLine> Next(std::chrono::milliseconds timeout) override;
  bool finished() const override;
  std::string Describe() const override;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Where `replay-telemetry` writes lines: a serial port or a UDP address.
class TelemetrySink {
 public:
  virtual ~TelemetrySink() = default;
  /// Sends one line; the sink adds the "\n". Throws std::runtime_error on an I/O failure.
  virtual void Write(std::string_view line) = 0;
  virtual std::string Describe() const = 0;
};

/// Opens `serial:PATH:BAUD` or `udp:[HOST:]PORT` (one datagram per line) for writing; throws
/// core::InputError for a malformed URI, a file: URI or a device that cannot be opened.
std::unique_ptr<TelemetrySink> OpenTelemetrySink(const std::string& uri);

}  // namespace navcal::tools
