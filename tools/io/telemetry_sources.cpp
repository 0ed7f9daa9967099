#include "tools/io/telemetry_sources.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <deque>
#include <fstream>
#include <iostream>
#include <thread>
#include <vector>

#include <asio.hpp>

#include "core/base/error.hpp"
#include "core/telemetry/line_assembler.hpp"
#include "core/telemetry/telemetry_log.hpp"
#include "core/telemetry/telemetry_protocol.hpp"

namespace navcal::tools {
namespace {

using Clock = std::chrono::steady_clock;
using core::InputError;
using core::ReceivedLine;

constexpr std::array<unsigned, 19> kStandardBauds = {1200,    1800,    2400,    4800,    9600,   19200,  38400,
                                                     57600,   115200,  230400,  460800,  500000, 576000, 921600,
                                                     1000000, 1152000, 1500000, 2000000, 3000000};

[[noreturn]] void BadUri(const std::string& uri, const std::string& what) {
  throw InputError("telemetry URI '" + uri + "': " + what +
                   " (expected serial:PATH:BAUD, udp:[HOST:]PORT or file:PATH)");
}

bool ParseUnsigned(std::string_view text, std::uint64_t max, std::uint64_t& out) {
  if (text.empty() || text.size() > 12) return false;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), out);
  return ec == std::errc() && ptr == text.data() + text.size() && out <= max;
}

asio::ip::address ParseAddress(const std::string& uri, const std::string& host) {
  if (host == "localhost") return asio::ip::make_address("127.0.0.1");
  std::error_code ec;
  const asio::ip::address address = asio::ip::make_address(host, ec);
  if (ec) BadUri(uri, "'" + host + "' is not an IP address");
  return address;
}

/// A text the protocol parser refuses for its length: the first bytes of an oversized line or
/// datagram, one byte beyond the protocol's bound, without CR or LF.
std::string OversizedText(std::string_view bytes) {
  std::string text(bytes.substr(0, core::kMaxTelemetryLineLength + 1));
  text.resize(core::kMaxTelemetryLineLength + 1, '#');
  std::replace_if(
      text.begin(), text.end(), [](char c) { return c == '\n' || c == '\r'; }, '?');
  return text;
}

double HostNow(const TelemetrySourceConfig& config) {
  return config.host_clock ? config.host_clock() : SteadyClockSeconds();
}

/// Runs the context until one handler ran or the deadline passed; a past deadline still runs the
/// handlers that are ready.
void RunOneUntil(asio::io_context& io, Clock::time_point deadline) {
  if (io.stopped()) io.restart();
  if (Clock::now() >= deadline) {
    io.poll_one();
  } else {
    io.run_one_until(deadline);
  }
}

void OpenSerialPort(asio::serial_port& port, const TelemetryUri& uri) {
  port.open(uri.path);
  port.set_option(asio::serial_port_base::baud_rate(uri.baud));
  port.set_option(asio::serial_port_base::character_size(8));
  port.set_option(asio::serial_port_base::parity(asio::serial_port_base::parity::none));
  port.set_option(asio::serial_port_base::stop_bits(asio::serial_port_base::stop_bits::one));
  port.set_option(asio::serial_port_base::flow_control(asio::serial_port_base::flow_control::none));
}

}  // namespace

double SteadyClockSeconds() { return std::chrono::duration<double>(Clock::now().time_since_epoch()).count(); }

TelemetryUri ParseTelemetryUri(const std::string& uri) {
  TelemetryUri out;
  out.text = uri;
  const std::size_t colon = uri.find(':');
  if (colon == std::string::npos) BadUri(uri, "no kind");
  const std::string kind = uri.substr(0, colon);
  const std::string rest = uri.substr(colon + 1);
  if (kind == "serial") {
    out.kind = TelemetryUri::Kind::kSerial;
    const std::size_t last = rest.rfind(':');
    if (last == std::string::npos) BadUri(uri, "missing baud rate");
    out.path = rest.substr(0, last);
    if (out.path.empty()) BadUri(uri, "empty device path");
    std::uint64_t baud = 0;
    if (!ParseUnsigned(std::string_view(rest).substr(last + 1), 10000000, baud) ||
        std::find(kStandardBauds.begin(), kStandardBauds.end(), baud) == kStandardBauds.end()) {
      BadUri(uri, "baud rate '" + rest.substr(last + 1) + "' is not a standard rate such as 115200");
    }
    out.baud = static_cast<unsigned>(baud);
  } else if (kind == "udp") {
    out.kind = TelemetryUri::Kind::kUdp;
    const std::size_t last = rest.rfind(':');
    std::string port_text = rest;
    if (last != std::string::npos) {
      if (last > 0) out.host = rest.substr(0, last);
      port_text = rest.substr(last + 1);
    }
    std::uint64_t port = 0;
    if (!ParseUnsigned(port_text, 65535, port)) BadUri(uri, "port '" + port_text + "' is not a number 0..65535");
    out.port = static_cast<std::uint16_t>(port);
    ParseAddress(uri, out.host);
  } else if (kind == "file") {
    out.kind = TelemetryUri::Kind::kFile;
    out.path = rest;
    if (out.path.empty()) BadUri(uri, "empty file path");
  } else {
    BadUri(uri, "unknown kind '" + kind + "'");
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// UDP

struct UdpTelemetrySource::Impl {
  TelemetryUri uri;
  TelemetrySourceConfig config;
  asio::io_context io;
  asio::ip::udp::socket socket{io};
  asio::ip::udp::endpoint sender;
  std::vector<char> buffer;
  std::deque<ReceivedLine> queue;
  bool receiving = false;

  void StartReceive() {
    receiving = true;
    socket.async_receive_from(asio::buffer(buffer), sender, [this](const std::error_code& ec, std::size_t n) {
      receiving = false;
      if (ec) return;  // e.g. an ICMP error from an earlier send; the next receive goes on
      const double t = HostNow(config);
      const std::string_view datagram(buffer.data(), n);
      // The buffer holds one byte more than the bound: a full buffer means an oversized datagram.
      if (n > config.max_datagram_bytes) {
        queue.push_back({t, OversizedText(datagram)});
        return;
      }
      // A datagram may carry several lines; its end also ends its last line.
      core::LineAssembler assembler(core::kMaxTelemetryLineLength);
      std::vector<core::AssembledLine> lines;
      assembler.Feed(datagram, lines);
      if (auto tail = assembler.Finish()) lines.push_back(std::move(*tail));
      for (auto& line : lines) queue.push_back({t, std::move(line.text)});
    });
  }
};

UdpTelemetrySource::UdpTelemetrySource(const TelemetryUri& uri, const TelemetrySourceConfig& config)
    : impl_(std::make_unique<Impl>()) {
  impl_->uri = uri;
  impl_->config = config;
  impl_->config.max_datagram_bytes = std::max<std::size_t>(config.max_datagram_bytes, 1);
  impl_->buffer.resize(impl_->config.max_datagram_bytes + 1);
  const asio::ip::udp::endpoint endpoint(ParseAddress(uri.text, uri.host), uri.port);
  std::error_code ec;
  impl_->socket.open(endpoint.protocol(), ec);
  // A large receive queue (the kernel caps it at net.core.rmem_max): a burst or a flood on the port
  // waits in it while the reader thread has no CPU, instead of pushing out the robot's lines.
  std::error_code ignored;
  if (!ec) impl_->socket.set_option(asio::socket_base::receive_buffer_size(4 << 20), ignored);
  if (!ec) impl_->socket.bind(endpoint, ec);
  if (ec) throw InputError("telemetry URI '" + uri.text + "': cannot bind UDP socket: " + ec.message());
}

UdpTelemetrySource::~UdpTelemetrySource() = default;

std::optional<ReceivedLine> UdpTelemetrySource::Next(std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (!s.queue.empty()) {
      ReceivedLine line = std::move(s.queue.front());
      s.queue.pop_front();
      return line;
    }
    if (!s.receiving) s.StartReceive();
    RunOneUntil(s.io, deadline);
    if (s.queue.empty() && Clock::now() >= deadline) return std::nullopt;
  }
}

std::string UdpTelemetrySource::Describe() const {
  return "udp:" + impl_->uri.host + ":" + std::to_string(local_port());
}

std::uint16_t UdpTelemetrySource::local_port() const {
  std::error_code ec;
  const auto endpoint = impl_->socket.local_endpoint(ec);
  return ec ? 0 : endpoint.port();
}

// ---------------------------------------------------------------------------------------------
// Serial

struct SerialTelemetrySource::Impl {
  TelemetryUri uri;
  TelemetrySourceConfig config;
  asio::io_context io;
  asio::serial_port port{io};
  core::LineAssembler assembler{core::kMaxTelemetryLineLength};
  std::vector<core::AssembledLine> lines;
  std::array<char, 4096> buffer{};
  std::deque<ReceivedLine> queue;
  bool reading = false;
  int disconnects = 0;
  Clock::time_point lost_at{};
  Clock::time_point next_reopen{};

  void StartRead() {
    reading = true;
    port.async_read_some(asio::buffer(buffer), [this](const std::error_code& ec, std::size_t n) {
      reading = false;
      if (ec == asio::error::operation_aborted) return;
      if (ec) {
        Lost(ec);
        return;
      }
      const double t = HostNow(config);
      lines.clear();
      assembler.Feed(std::string_view(buffer.data(), n), lines);
      for (auto& line : lines) queue.push_back({t, std::move(line.text)});
    });
  }

  void Lost(const std::error_code& ec) {
    std::error_code ignored;
    port.close(ignored);
    assembler.Reset();  // the rest of that line is gone with the device
    ++disconnects;
    lost_at = Clock::now();
    next_reopen = lost_at + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>(config.serial_reopen_interval_s));
    std::cerr << "navcal: telemetry " << uri.text << ": device lost (" << ec.message() << "), retrying every "
              << config.serial_reopen_interval_s << " s\n";
  }

  void TryReopen() {
    std::error_code ec;
    try {
      OpenSerialPort(port, uri);
    } catch (const std::system_error& e) {
      ec = e.code();
    }
    if (ec) {
      std::error_code ignored;
      port.close(ignored);
      next_reopen = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(config.serial_reopen_interval_s));
      return;
    }
    const double away_s = std::chrono::duration<double>(Clock::now() - lost_at).count();
    std::cerr << "navcal: telemetry " << uri.text << ": device back after " << away_s << " s\n";
  }
};

SerialTelemetrySource::SerialTelemetrySource(const TelemetryUri& uri, const TelemetrySourceConfig& config)
    : impl_(std::make_unique<Impl>()) {
  impl_->uri = uri;
  impl_->config = config;
  impl_->config.serial_reopen_interval_s = std::max(config.serial_reopen_interval_s, 0.01);
  try {
    OpenSerialPort(impl_->port, uri);
  } catch (const std::system_error& e) {
    throw InputError("telemetry URI '" + uri.text + "': cannot open serial device: " + e.code().message());
  }
}

SerialTelemetrySource::~SerialTelemetrySource() = default;

std::optional<ReceivedLine> SerialTelemetrySource::Next(std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    if (!s.queue.empty()) {
      ReceivedLine line = std::move(s.queue.front());
      s.queue.pop_front();
      return line;
    }
    if (!s.port.is_open()) {
      if (Clock::now() >= s.next_reopen) s.TryReopen();
      if (!s.port.is_open()) {
        const auto wake = std::min(deadline, s.next_reopen);
        std::this_thread::sleep_until(wake);
        if (Clock::now() >= deadline) return std::nullopt;
        continue;
      }
    }
    if (!s.reading) s.StartRead();
    RunOneUntil(s.io, deadline);
    if (s.queue.empty() && Clock::now() >= deadline) return std::nullopt;
  }
}

std::string SerialTelemetrySource::Describe() const { return impl_->uri.text; }
bool SerialTelemetrySource::connected() const { return impl_->port.is_open(); }
int SerialTelemetrySource::disconnects() const { return impl_->disconnects; }

// ---------------------------------------------------------------------------------------------
// File

struct FileTelemetrySource::Impl {
  TelemetryUri uri;
  TelemetrySourceConfig config;
  std::ifstream in;
  core::LineAssembler assembler{core::kMaxTelemetryLogLineLength};
  std::vector<core::AssembledLine> lines;
  std::string chunk = std::string(1 << 16, '\0');
  std::deque<ReceivedLine> queue;
  bool eof = false;
  double last_time_s = 0.0;
  bool started = false;
  Clock::time_point start_wall{};
  double start_time_s = 0.0;

  void Take(core::AssembledLine& line) {
    if (line.oversized) {
      queue.push_back({last_time_s, OversizedText(line.text)});
    } else if (auto received = core::ParseTelemetryLogLine(line.text)) {
      last_time_s = received->host_time_s;
      queue.push_back(std::move(*received));
    } else {
      queue.push_back({last_time_s, std::string()});  // no host time: a syntax error downstream
    }
  }

  /// Reads until a line is queued or the file ends.
  void Fill() {
    while (queue.empty() && !eof) {
      in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
      const auto got = static_cast<std::size_t>(in.gcount());
      lines.clear();
      if (got > 0) assembler.Feed(std::string_view(chunk.data(), got), lines);
      if (got == 0 || !in) {
        eof = true;
        if (auto tail = assembler.Finish()) lines.push_back(std::move(*tail));
      }
      for (auto& line : lines) Take(line);
    }
  }
};

FileTelemetrySource::FileTelemetrySource(const TelemetryUri& uri, const TelemetrySourceConfig& config)
    : impl_(std::make_unique<Impl>()) {
  impl_->uri = uri;
  impl_->config = config;
  impl_->in.open(uri.path, std::ios::binary);
  if (!impl_->in) throw InputError(uri.path + ": cannot open telemetry log");
  impl_->Fill();
}

FileTelemetrySource::~FileTelemetrySource() = default;

std::optional<ReceivedLine> FileTelemetrySource::Next(std::chrono::milliseconds timeout) {
  Impl& s = *impl_;
  s.Fill();
  if (s.queue.empty()) return std::nullopt;
  if (s.config.file_realtime) {
    const double t = s.queue.front().host_time_s;
    if (!s.started) {
      s.started = true;
      s.start_wall = Clock::now();
      s.start_time_s = t;
    }
    // Recorded pace: the line is due when as much wall time has passed as host time did.
    const auto due = s.start_wall + std::chrono::duration_cast<Clock::duration>(
                                        std::chrono::duration<double>(std::max(t - s.start_time_s, 0.0)));
    const auto deadline = Clock::now() + timeout;
    if (due > deadline) {
      std::this_thread::sleep_until(deadline);
      return std::nullopt;
    }
    std::this_thread::sleep_until(due);
  }
  ReceivedLine line = std::move(s.queue.front());
  s.queue.pop_front();
  s.Fill();  // look ahead so that finished() is true right after the last line
  return line;
}

bool FileTelemetrySource::finished() const { return impl_->eof && impl_->queue.empty(); }
std::string FileTelemetrySource::Describe() const { return impl_->uri.text; }

// ---------------------------------------------------------------------------------------------

std::unique_ptr<core::TelemetrySource> OpenTelemetrySource(const std::string& uri,
                                                           const TelemetrySourceConfig& config) {
  const TelemetryUri parsed = ParseTelemetryUri(uri);
  switch (parsed.kind) {
    case TelemetryUri::Kind::kSerial:
      return std::make_unique<SerialTelemetrySource>(parsed, config);
    case TelemetryUri::Kind::kUdp:
      return std::make_unique<UdpTelemetrySource>(parsed, config);
    case TelemetryUri::Kind::kFile:
      return std::make_unique<FileTelemetrySource>(parsed, config);
  }
  BadUri(uri, "unknown kind");
}

// ---------------------------------------------------------------------------------------------
// Sinks

namespace {

class SerialSink : public TelemetrySink {
 public:
  explicit SerialSink(const TelemetryUri& uri) : uri_(uri) {
    try {
      OpenSerialPort(port_, uri);
    } catch (const std::system_error& e) {
      throw InputError("telemetry URI '" + uri.text + "': cannot open serial device: " + e.code().message());
    }
  }
  void Write(std::string_view line) override {
    std::string out(line);
    out += '\n';
    asio::write(port_, asio::buffer(out));
  }
  std::string Describe() const override { return uri_.text; }

 private:
  TelemetryUri uri_;
  asio::io_context io_;
  asio::serial_port port_{io_};
};

class UdpSink : public TelemetrySink {
 public:
  explicit UdpSink(const TelemetryUri& uri) : uri_(uri), target_(ParseAddress(uri.text, uri.host), uri.port) {
    if (uri.port == 0) BadUri(uri.text, "a UDP target needs a port");
    std::error_code ec;
    socket_.open(target_.protocol(), ec);
    if (ec) throw InputError("telemetry URI '" + uri.text + "': cannot open UDP socket: " + ec.message());
  }
  void Write(std::string_view line) override {
    std::string out(line);
    out += '\n';
    std::error_code ec;
    socket_.send_to(asio::buffer(out), target_, 0, ec);
    // Nobody listening yet (ICMP port unreachable) is not a failure for a datagram link.
    if (ec && ec != asio::error::connection_refused) throw std::system_error(ec, "udp send to " + uri_.text);
  }
  std::string Describe() const override { return "udp:" + uri_.host + ":" + std::to_string(uri_.port); }

 private:
  TelemetryUri uri_;
  asio::io_context io_;
  asio::ip::udp::endpoint target_;
  asio::ip::udp::socket socket_{io_};
};

}  // namespace

std::unique_ptr<TelemetrySink> OpenTelemetrySink(const std::string& uri) {
  const TelemetryUri parsed = ParseTelemetryUri(uri);
  switch (parsed.kind) {
    case TelemetryUri::Kind::kSerial:
      return std::make_unique<SerialSink>(parsed);
    case TelemetryUri::Kind::kUdp:
      return std::make_unique<UdpSink>(parsed);
    case TelemetryUri::Kind::kFile:
      break;
  }
  BadUri(uri, "telemetry can only be sent to serial:PATH:BAUD or udp:[HOST:]PORT");
}

}  // namespace navcal::tools
