#include "core/telemetry/telemetry_log.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "core/base/error.hpp"
#include "core/telemetry/line_assembler.hpp"

namespace navcal::core {
namespace {

TelemetrySample Sample(int robot_id, std::uint32_t seq) {
  TelemetrySample s;
  s.robot_id = robot_id;
  s.seq = seq;
  s.robot_time_us = 20000 * static_cast<std::int64_t>(seq);
  s.enc_left = 10 * static_cast<std::int64_t>(seq);
  s.enc_right = -11 * static_cast<std::int64_t>(seq);
  s.x_um = 1500 * static_cast<std::int64_t>(seq);
  s.theta_urad = -3141592;
  return s;
}

std::string LogLine(double t, std::string_view raw) { return FormatTelemetryLogLine(t, raw) + "\n"; }

std::string TempPath(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("navcal_telemetry_log_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

std::vector<AssembledLine> Assemble(std::size_t max_length, std::string_view bytes, std::size_t chunk) {
  LineAssembler assembler(max_length);
  std::vector<AssembledLine> out;
  for (std::size_t at = 0; at < bytes.size(); at += chunk) assembler.Feed(bytes.substr(at, chunk), out);
  if (auto tail = assembler.Finish()) out.push_back(*tail);
  return out;
}

TEST(LineAssembler, CutsLinesTheSameWayWhateverTheChunking) {
  const std::string bytes = "abc\r\ndef\n\n\r\nghi";
  for (std::size_t chunk : {1, 2, 3, 7, 100}) {
    const auto lines = Assemble(10, bytes, chunk);
    ASSERT_EQ(lines.size(), 3u) << "chunk " << chunk;
    EXPECT_EQ(lines[0].text, "abc");
    EXPECT_EQ(lines[1].text, "def");
    EXPECT_EQ(lines[2].text, "ghi");
    for (const auto& line : lines) EXPECT_FALSE(line.oversized);
  }
}

TEST(LineAssembler, DiscardsAnOversizedLineUpToItsEnd) {
  const std::string bytes = "0123456789\n" + std::string(5000, 'x') + "\r\r\nok\n0123456789A\n";
  for (std::size_t chunk : {1, 13, 4096}) {
    const auto lines = Assemble(10, bytes, chunk);
    ASSERT_EQ(lines.size(), 4u) << "chunk " << chunk;
    EXPECT_EQ(lines[0].text, "0123456789");  // exactly the bound is accepted
    EXPECT_FALSE(lines[0].oversized);
    EXPECT_TRUE(lines[1].oversized);
    EXPECT_EQ(lines[1].text.size(), 11u);  // bounded, one byte beyond max_length
    EXPECT_EQ(lines[2].text, "ok");
    EXPECT_TRUE(lines[3].oversized);
  }
  // A line of max_length + 1 bytes ending in CR-CR is still oversized, and its text does not end
  // in CR (a parser that strips CR must still see it as too long).
  const auto lines = Assemble(10, "0123456789\r\r\n", 5);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_TRUE(lines[0].oversized);
  EXPECT_NE(lines[0].text.back(), '\r');
  EXPECT_EQ(ParseTelemetryLine(std::string(kMaxTelemetryLineLength, 'x') + "\r\r").error, LineError::kSyntax);
  const auto long_line = Assemble(kMaxTelemetryLineLength, std::string(kMaxTelemetryLineLength, 'x') + "\r\r\n", 1);
  ASSERT_EQ(long_line.size(), 1u);
  EXPECT_EQ(ParseTelemetryLine(long_line[0].text).error, LineError::kLength);
}

TEST(TelemetryLogLine, FormatsSixDecimalsAndParsesBack) {
  EXPECT_EQ(FormatTelemetryLogLine(12.5, "$X"), "12.500000 $X");
  EXPECT_EQ(FormatTelemetryLogLine(1.0, "a\nb\rc"), "1.000000 a?b?c");
  const auto back = ParseTelemetryLogLine("1765638000.123456 $NAV,1");
  ASSERT_TRUE(back);
  EXPECT_NEAR(back->host_time_s, 1765638000.123456, 1e-6);  // a double holds 16 digits: 1 us here
  EXPECT_EQ(back->text, "$NAV,1");
  EXPECT_FALSE(ParseTelemetryLogLine("$NAV,1,2"));
  EXPECT_FALSE(ParseTelemetryLogLine(" $NAV"));
  EXPECT_FALSE(ParseTelemetryLogLine("12.5"));
  EXPECT_FALSE(ParseTelemetryLogLine("12.5x $NAV"));
  EXPECT_FALSE(ParseTelemetryLogLine("nan $NAV"));
  EXPECT_FALSE(ParseTelemetryLogLine("inf $NAV"));
}

TEST(TelemetryLog, CountsEveryKindOfBadLineAndKeepsTheGoodOnes) {
  std::string content;
  content += LogLine(0.0, FormatTelemetryLine(Sample(1, 0)));
  std::string bad_checksum = FormatTelemetryLine(Sample(1, 1));
  bad_checksum[bad_checksum.size() - 1] = bad_checksum.back() == '0' ? '1' : '0';
  content += LogLine(0.01, bad_checksum);                                   // checksum
  content += LogLine(0.02, std::string(kMaxTelemetryLineLength + 1, 'x'));  // length
  content += LogLine(0.03, "$NAV,1,2,3");                                   // syntax
  std::string v2 = FormatTelemetryLine(Sample(1, 2)).substr(1);
  v2 = v2.substr(0, v2.find('*'));
  v2[4] = '2';  // "NAV,2,..."
  unsigned sum = 0;
  for (char c : v2) sum ^= static_cast<unsigned char>(c);
  char hex[3];
  std::snprintf(hex, sizeof hex, "%02X", sum);
  content += LogLine(0.04, "$" + v2 + "*" + hex);  // version
  content += "$NAV,no,host,time\n";                // no host time: syntax
  content += LogLine(0.05, FormatTelemetryLine(Sample(1, 3)));
  content += LogLine(0.06, FormatTelemetryLine(Sample(1, 3)));  // duplicate
  content += LogLine(0.07, FormatTelemetryLine(Sample(2, 3)));  // same seq, other robot
  content += std::string("0.08 \0\0\0\0garbage", 17) + "\n";    // NUL bytes: syntax
  content += "0.09 " + std::string(5000, '$') + "\n";           // 5000-byte log line: length
  content += LogLine(0.10, FormatTelemetryLine(Sample(1, 4)));
  const std::string truncated = LogLine(0.11, FormatTelemetryLine(Sample(1, 5)));
  content += truncated.substr(0, truncated.size() / 2);  // cut mid-line: checksum or syntax

  const TelemetryLog log = ParseTelemetryLog(content);
  ASSERT_EQ(log.samples.size(), 4u);
  EXPECT_EQ(log.samples[0].sample, Sample(1, 0));
  EXPECT_DOUBLE_EQ(log.samples[1].host_time_s, 0.05);
  EXPECT_EQ(log.samples[1].sample, Sample(1, 3));
  EXPECT_EQ(log.samples[2].sample, Sample(2, 3));
  EXPECT_EQ(log.samples[3].sample, Sample(1, 4));
  EXPECT_EQ(log.stats.lines, 13);
  EXPECT_EQ(log.stats.samples, 4);
  EXPECT_EQ(log.stats.duplicates, 1);
  EXPECT_EQ(log.stats.bad_lines, 8);
  EXPECT_EQ(log.stats.bad_by_kind.at("checksum"), 1);
  EXPECT_EQ(log.stats.bad_by_kind.at("length"), 2);
  EXPECT_EQ(log.stats.bad_by_kind.at("syntax"), 4);  // "$NAV,1,2,3", no host time, NULs, truncated
  EXPECT_EQ(log.stats.bad_by_kind.at("version"), 1);
  EXPECT_EQ(log.stats.bad_by_kind.at("robot_id"), 0);
}

TEST(TelemetryLog, RefusesRobotsNotAskedFor) {
  std::string content;
  for (int id : {1, 2, 1, 3}) content += LogLine(0.0, FormatTelemetryLine(Sample(id, static_cast<std::uint32_t>(id))));
  const TelemetryLog log = ParseTelemetryLog(content, TelemetryCheckerConfig{{1, 3}});
  EXPECT_EQ(log.stats.samples, 2);  // robot 1 once (the second is a duplicate), robot 3
  EXPECT_EQ(log.stats.duplicates, 1);
  EXPECT_EQ(log.stats.bad_by_kind.at("robot_id"), 1);
}

TEST(TelemetryLog, SurvivesAFloodOfGarbage) {
  // Random bytes (NULs, CRs, LFs, '$', '*' and digits over-represented) around good lines: every
  // good line that is not touched by the garbage on its own line must come back.
  std::mt19937 rng(7);
  const std::string alphabet = std::string("\0\r\n$*,0123456789ABCDEF NAV.", 27);
  std::string content;
  int good = 0;
  for (int block = 0; block < 300; ++block) {
    const int n = static_cast<int>(rng() % 600);
    for (int i = 0; i < n; ++i) {
      content += rng() % 2 ? alphabet[rng() % alphabet.size()] : static_cast<char>(rng() % 256);
    }
    content += "\n";
    content += LogLine(block, FormatTelemetryLine(Sample(1, static_cast<std::uint32_t>(block))));
    ++good;
  }
  const TelemetryLog log = ParseTelemetryLog(content);
  EXPECT_EQ(log.stats.samples, good);
  EXPECT_EQ(log.stats.lines, log.stats.samples + log.stats.bad_lines + log.stats.duplicates);
  std::int64_t by_kind = 0;
  for (const auto& [kind, count] : log.stats.bad_by_kind) by_kind += count;
  EXPECT_EQ(by_kind, log.stats.bad_lines);
  EXPECT_GT(log.stats.bad_lines, 100);
}

TEST(TelemetryLog, WriterAndReaderRoundTrip) {
  const std::string path = TempPath("roundtrip.log");
  std::filesystem::remove(path);
  {
    TelemetryLogWriter writer(path, TelemetryLogWriterConfig{0.0, {}});
    for (std::uint32_t i = 0; i < 50; ++i) {
      writer.Append(ReceivedLine{1765638000.0 + 0.02 * i, FormatTelemetryLine(Sample(1, i))});
    }
    writer.Append(ReceivedLine{1765638001.0, "garbage"});
  }
  const TelemetryLog log = ReadTelemetryLog(path);
  ASSERT_EQ(log.samples.size(), 50u);
  for (std::uint32_t i = 0; i < 50; ++i) {
    EXPECT_EQ(log.samples[i].sample, Sample(1, i));
    EXPECT_NEAR(log.samples[i].host_time_s, 1765638000.0 + 0.02 * i, 1.5e-6);  // 6 decimals + double rounding
  }
  EXPECT_EQ(log.stats.bad_by_kind.at("syntax"), 1);
  EXPECT_THROW(ReadTelemetryLog(TempPath("missing.log")), InputError);
}

TEST(TelemetryLog, AWriterReplacesTheLogOfAnEarlierRecording) {
  // `navcal run` twice into one --out used to append: 626 lines, then 1252.
  const std::string path = TempPath("replaced.log");
  for (int run = 0; run < 2; ++run) {
    TelemetryLogWriter writer(path, TelemetryLogWriterConfig{0.0, {}});
    for (std::uint32_t i = 0; i < 10; ++i)
      writer.Append(ReceivedLine{100.0 + 0.02 * i, FormatTelemetryLine(Sample(1, i))});
  }
  EXPECT_EQ(ReadTelemetryLog(path).samples.size(), 10u);
}

TEST(TelemetryLog, WriterFlushesWhenTheIntervalHasPassed) {
  const std::string path = TempPath("flush.log");
  std::filesystem::remove(path);
  double now = 100.0;
  TelemetryLogWriter writer(path, TelemetryLogWriterConfig{1.0, [&now] { return now; }});
  const auto on_disk = [&] {
    return ParseTelemetryLog([&] {
             std::ifstream in(path, std::ios::binary);
             std::stringstream ss;
             ss << in.rdbuf();
             return ss.str();
           }())
        .stats.samples;
  };
  now = 100.2;
  writer.Append(ReceivedLine{1.0, FormatTelemetryLine(Sample(1, 1))});
  EXPECT_EQ(on_disk(), 0);  // buffered: less than a second since the last write
  now = 100.9;
  writer.FlushIfDue();
  EXPECT_EQ(on_disk(), 0);
  now = 101.0;
  writer.FlushIfDue();
  EXPECT_EQ(on_disk(), 1);
  now = 101.5;
  writer.Append(ReceivedLine{2.0, FormatTelemetryLine(Sample(1, 2))});
  now = 102.1;
  writer.Append(ReceivedLine{3.0, FormatTelemetryLine(Sample(1, 3))});  // a due append writes both
  EXPECT_EQ(on_disk(), 3);
}

}  // namespace
}  // namespace navcal::core
