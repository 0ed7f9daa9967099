#include "tools/io/telemetry_sources.hpp"

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <pty.h>
#include <sys/socket.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <thread>

#include "core/base/error.hpp"
#include "core/telemetry/telemetry_log.hpp"

namespace navcal::tools {
namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

core::TelemetrySample Sample(std::uint32_t seq) {
  core::TelemetrySample s;
  s.robot_id = 3;
  s.seq = seq;
  s.robot_time_us = 20000 * static_cast<std::int64_t>(seq);
  s.x_um = 1000 * static_cast<std::int64_t>(seq);
  return s;
}
std::string Line(std::uint32_t seq) { return core::FormatTelemetryLine(Sample(seq)); }

std::filesystem::path TempDir(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("navcal_telemetry_sources_test_" + std::to_string(::getpid())) / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

/// Collects lines from a source until `count` arrived or `limit` passed (2 s for every socket and
/// pty wait; more only where a navcal process has to start first, which a loaded machine slows).
std::vector<core::ReceivedLine> Collect(core::TelemetrySource& source, std::size_t count,
                                        std::chrono::milliseconds limit = 2000ms) {
  std::vector<core::ReceivedLine> lines;
  const auto deadline = Clock::now() + limit;
  while (lines.size() < count && Clock::now() < deadline) {
    if (auto line = source.Next(100ms)) lines.push_back(std::move(*line));
  }
  return lines;
}

/// A pseudo-terminal pair in raw mode, opened by the test: the master plays the radio modem.
struct Pty {
  int master = -1, slave = -1;
  std::string slave_path;
  Pty() {
    char name[256] = {};
    if (::openpty(&master, &slave, name, nullptr, nullptr) != 0) return;
    slave_path = name;
    termios tio{};
    ::tcgetattr(slave, &tio);
    ::cfmakeraw(&tio);  // no echo, no CR/LF translation before the source sets its own mode
    ::tcsetattr(slave, TCSANOW, &tio);
  }
  ~Pty() { Close(); }
  void Close() {
    if (master >= 0) ::close(master);
    if (slave >= 0) ::close(slave);
    master = slave = -1;
  }
  void Write(std::string_view bytes) const {
    while (!bytes.empty()) {
      const ssize_t n = ::write(master, bytes.data(), bytes.size());
      if (n <= 0) return;
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
  }
  /// Reads from the master until `lines` line ends arrived or `limit` passed.
  std::string ReadLines(int lines, std::chrono::milliseconds limit) const {
    std::string out;
    const auto deadline = Clock::now() + limit;
    while (std::count(out.begin(), out.end(), '\n') < lines && Clock::now() < deadline) {
      pollfd p{master, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char buffer[512];
      const ssize_t n = ::read(master, buffer, sizeof buffer);
      if (n <= 0) break;
      out.append(buffer, static_cast<std::size_t>(n));
    }
    return out;
  }
};

core::TelemetryStats Check(const std::vector<core::ReceivedLine>& lines, std::vector<core::TimedSample>* samples) {
  core::TelemetryChecker checker;
  for (const auto& line : lines) {
    if (auto sample = checker.Accept(line); sample && samples) samples->push_back(*sample);
  }
  return checker.stats();
}

TEST(TelemetryUri, ParsesTheThreeKinds) {
  const TelemetryUri serial = ParseTelemetryUri("serial:/dev/ttyUSB0:115200");
  EXPECT_EQ(serial.kind, TelemetryUri::Kind::kSerial);
  EXPECT_EQ(serial.path, "/dev/ttyUSB0");
  EXPECT_EQ(serial.baud, 115200u);
  const TelemetryUri udp_default = ParseTelemetryUri("udp:5555");
  EXPECT_EQ(udp_default.kind, TelemetryUri::Kind::kUdp);
  EXPECT_EQ(udp_default.host, "127.0.0.1");
  EXPECT_EQ(udp_default.port, 5555);
  EXPECT_EQ(ParseTelemetryUri("udp::6000").host, "127.0.0.1");
  const TelemetryUri udp = ParseTelemetryUri("udp:0.0.0.0:6000");
  EXPECT_EQ(udp.host, "0.0.0.0");
  EXPECT_EQ(udp.port, 6000);
  const TelemetryUri file = ParseTelemetryUri("file:run/telemetry.log");
  EXPECT_EQ(file.kind, TelemetryUri::Kind::kFile);
  EXPECT_EQ(file.path, "run/telemetry.log");
}

TEST(TelemetryUri, RefusesMalformedOnesWithAClearError) {
  for (const char* bad :
       {"", "serial", "serial:/dev/ttyUSB0", "serial:/dev/ttyUSB0:fast", "serial::115200", "serial:/dev/ttyUSB0:1234",
        "udp:", "udp:70000", "udp:host.invalid:5", "udp:1.2.3:5", "file:", "tcp:1.2.3.4:5", "/dev/ttyUSB0"}) {
    try {
      ParseTelemetryUri(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find("telemetry URI '" + std::string(bad) + "'"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(OpenTelemetrySource("file:/nonexistent/telemetry.log"), core::InputError);
  EXPECT_THROW(OpenTelemetrySource("serial:/nonexistent/tty:9600"), core::InputError);
  EXPECT_THROW(OpenTelemetrySink("file:/tmp/x.log"), core::InputError);
  EXPECT_THROW(OpenTelemetrySink("udp:127.0.0.1:0"), core::InputError);
}

std::string WriteLog(const std::filesystem::path& dir, double step_s) {
  const std::string path = (dir / "telemetry.log").string();
  {
    core::TelemetryLogWriter writer(path, core::TelemetryLogWriterConfig{0.0, {}});
    writer.Append({10.0, Line(0)});
    writer.Append({10.0 + step_s, "$garbage"});
    writer.Append({10.0 + 2 * step_s, Line(1)});
  }
  std::ofstream(path, std::ios::app) << "no host time\n"
                                     << "10.9 " << std::string(3000, 'x') << "\n"
                                     << core::FormatTelemetryLogLine(10.0 + 3 * step_s, Line(2)) << "\n";
  return path;
}

TEST(FileTelemetrySource, ReplaysARecordingAtFullSpeedWithTheCountsOfTheLogReader) {
  const auto dir = TempDir("file_full");
  const std::string path = WriteLog(dir, 0.5);
  const auto source = OpenTelemetrySource("file:" + path);
  std::vector<core::ReceivedLine> lines;
  while (!source->finished()) {
    auto line = source->Next(0ms);
    ASSERT_TRUE(line) << "a file source at full speed never times out before its end";
    lines.push_back(*line);
  }
  EXPECT_FALSE(source->Next(0ms));
  std::vector<core::TimedSample> samples;
  const core::TelemetryStats stats = Check(lines, &samples);
  const core::TelemetryLog log = core::ReadTelemetryLog(path);
  EXPECT_EQ(stats.lines, log.stats.lines);
  EXPECT_EQ(stats.bad_by_kind, log.stats.bad_by_kind);
  EXPECT_EQ(stats.bad_by_kind.at("length"), 1);
  EXPECT_EQ(stats.bad_by_kind.at("syntax"), 2);  // "$garbage" and the line without host time
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_DOUBLE_EQ(samples[2].host_time_s, 11.5);  // recorded host times are kept
  EXPECT_EQ(samples[2].sample, Sample(2));
}

TEST(FileTelemetrySource, KeepsTheRecordedPace) {
  const auto dir = TempDir("file_paced");
  const std::string path = WriteLog(dir, 0.15);
  TelemetrySourceConfig config;
  config.file_realtime = true;
  const auto source = OpenTelemetrySource("file:" + path, config);
  const auto start = Clock::now();
  ASSERT_TRUE(source->Next(0ms));  // the first line is due at once
  // The next one is due 0.15 s later: a zero timeout cannot get it unless this thread stalled that long.
  EXPECT_FALSE(source->Next(0ms));
  const auto lines = Collect(*source, 5);
  ASSERT_EQ(lines.size(), 5u);
  EXPECT_TRUE(source->finished());
  // Three steps of 0.15 s in the recording: sleeping never returns early, so at least 0.45 s passed.
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - start).count(), 0.45);
}

TEST(UdpTelemetrySource, SplitsDatagramsIntoBoundedLines) {
  UdpTelemetrySource source(ParseTelemetryUri("udp:127.0.0.1:0"), {});
  ASSERT_NE(source.local_port(), 0);
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in to{};
  to.sin_family = AF_INET;
  to.sin_port = htons(source.local_port());
  to.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  const auto send = [&](const std::string& datagram) {
    ::sendto(fd, datagram.data(), datagram.size(), 0, reinterpret_cast<const sockaddr*>(&to), sizeof to);
  };
  send(Line(1) + "\r\n" + Line(2) + "\n");       // two lines in one datagram
  send(Line(3));                                 // the datagram's end ends the line
  send(std::string(5000, '$'));                  // oversized datagram: one length error
  send(std::string(300, '#') + "\n" + Line(4));  // oversized line, then a good one
  send(std::string("\0\0\xff garbage", 11));     // NUL bytes: a syntax error
  const auto lines = Collect(source, 7);
  ::close(fd);
  ASSERT_EQ(lines.size(), 7u);
  std::vector<core::TimedSample> samples;
  const core::TelemetryStats stats = Check(lines, &samples);
  ASSERT_EQ(samples.size(), 4u);
  for (std::uint32_t i = 0; i < 4; ++i) EXPECT_EQ(samples[i].sample, Sample(i + 1));
  EXPECT_EQ(stats.bad_by_kind.at("length"), 2);
  EXPECT_EQ(stats.bad_by_kind.at("syntax"), 1);
  for (const auto& line : lines) EXPECT_LE(line.text.size(), core::kMaxTelemetryLineLength + 1);
}

TEST(SerialTelemetrySource, ReadsAPseudoTerminalInAnyChunking) {
  Pty pty;
  ASSERT_GE(pty.master, 0) << "openpty failed";
  const auto source = OpenTelemetrySource("serial:" + pty.slave_path + ":115200");
  std::string stream = Line(1) + "\r\n" + std::string(5000, 'z') + "\n" + Line(2) + "\n" + std::string("\0\0\0", 3) +
                       "\n" + Line(3) + "\n";
  // Write in uneven pieces, as a radio modem delivers bytes.
  for (std::size_t at = 0; at < stream.size(); at += 37) pty.Write(std::string_view(stream).substr(at, 37));
  const auto lines = Collect(*source, 5);
  ASSERT_EQ(lines.size(), 5u);
  std::vector<core::TimedSample> samples;
  const core::TelemetryStats stats = Check(lines, &samples);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_EQ(samples[2].sample, Sample(3));
  EXPECT_EQ(stats.bad_by_kind.at("length"), 1);
  EXPECT_EQ(stats.bad_by_kind.at("syntax"), 1);
}

TEST(SerialTelemetrySource, SurvivesTheDeviceBeingUnpluggedAndPluggedBackIn) {
  const auto dir = TempDir("replug");
  const std::string link = (dir / "ttyRADIO").string();
  auto pty = std::make_unique<Pty>();
  ASSERT_GE(pty->master, 0);
  std::filesystem::create_symlink(pty->slave_path, link);
  TelemetrySourceConfig config;
  config.serial_reopen_interval_s = 0.05;
  SerialTelemetrySource source(ParseTelemetryUri("serial:" + link + ":57600"), config);
  pty->Write(Line(1) + "\n" + Line(2).substr(0, 20));  // the second line is cut by the unplug
  auto lines = Collect(source, 1);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].text, Line(1));

  // Unplug: the device node goes away (the USB adapter's /dev/ttyUSB0 would, too).
  pty.reset();
  std::filesystem::remove(link);
  const auto deadline = Clock::now() + 2s;
  while (source.disconnects() == 0 && Clock::now() < deadline) EXPECT_FALSE(source.Next(50ms));
  ASSERT_EQ(source.disconnects(), 1);
  EXPECT_FALSE(source.connected());
  EXPECT_FALSE(source.Next(100ms));  // still unplugged: the source waits, it does not fail

  // Plug back in: a new device at the same path.
  pty = std::make_unique<Pty>();
  ASSERT_GE(pty->master, 0);
  std::filesystem::create_symlink(pty->slave_path, link);
  pty->Write(Line(3) + "\n");
  lines = Collect(source, 1);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].text, Line(3));  // nothing of the half line from before the unplug
  EXPECT_TRUE(source.connected());
  EXPECT_EQ(source.disconnects(), 1);
}

const std::string kNavcal = NAVCAL_BINARY_DIR "/tools/navcal";
/// navcal starts in about 0.1 s on an idle machine and near 1 s on a loaded one (dynamic OpenCV).
constexpr std::chrono::milliseconds kProcessLimit = 5000ms;

int RunNavcal(const std::string& args) {
  const int status = std::system((kNavcal + " " + args + " 2>/dev/null").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string WriteRecording(const std::filesystem::path& dir, int lines, double step_s) {
  core::TelemetryLogWriter writer((dir / "telemetry.log").string(), core::TelemetryLogWriterConfig{0.0, {}});
  for (int i = 0; i < lines; ++i) writer.Append({100.0 + step_s * i, Line(static_cast<std::uint32_t>(i))});
  return dir.string();
}

TEST(ReplayTelemetry, PlaysARecordingIntoAPseudoTerminal) {
  const auto dir = TempDir("replay_serial");
  WriteRecording(dir, 5, 0.05);
  Pty pty;
  ASSERT_GE(pty.master, 0);
  auto status = std::async(std::launch::async, [&] {
    return RunNavcal("replay-telemetry --recording " + dir.string() + " --to serial:" + pty.slave_path + ":115200");
  });
  const std::string received = pty.ReadLines(5, kProcessLimit);
  EXPECT_EQ(status.get(), 0);
  std::string expected;
  for (std::uint32_t i = 0; i < 5; ++i) expected += Line(i) + "\n";
  EXPECT_EQ(received, expected);
}

TEST(ReplayTelemetry, PlaysARecordingIntoAUdpSourceAtItsPace) {
  const auto dir = TempDir("replay_udp");
  WriteRecording(dir, 4, 0.1);
  UdpTelemetrySource source(ParseTelemetryUri("udp:0"), {});
  const auto start = Clock::now();
  auto status = std::async(std::launch::async, [&] {
    return RunNavcal("replay-telemetry --recording " + dir.string() +
                     " --to udp:127.0.0.1:" + std::to_string(source.local_port()));
  });
  const auto lines = Collect(source, 4, kProcessLimit);
  EXPECT_EQ(status.get(), 0);
  ASSERT_EQ(lines.size(), 4u);
  for (std::uint32_t i = 0; i < 4; ++i) EXPECT_EQ(lines[i].text, Line(i));
  // Three recorded steps of 0.1 s: the replay sleeps at least that long.
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - start).count(), 0.3);
}

TEST(ReplayTelemetry, ExitsWithTwoOnBadInput) {
  const auto dir = TempDir("replay_bad");
  EXPECT_EQ(RunNavcal("replay-telemetry --recording " + (dir / "missing").string() + " --to udp:5555"), 2);
  EXPECT_EQ(RunNavcal("replay-telemetry --recording " + dir.string() + " --to udp:5555"), 2);  // no telemetry.log
  WriteRecording(dir, 1, 0.1);
  EXPECT_EQ(RunNavcal("replay-telemetry --recording " + dir.string() + " --to bogus:5555"), 2);
  EXPECT_EQ(RunNavcal("replay-telemetry --recording " + dir.string() + " --to serial:/nonexistent/tty:9600"), 2);
}

}  // namespace
}  // namespace navcal::tools
