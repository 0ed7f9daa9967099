#include "core/telemetry/telemetry_log.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "core/base/error.hpp"
#include "core/telemetry/line_assembler.hpp"

namespace navcal::core {
namespace {

double SteadySeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

/// Cuts a telemetry.log into lines and checks each one.
class LogReader {
 public:
  explicit LogReader(const TelemetryCheckerConfig& config) : checker_(config), assembler_(kMaxTelemetryLogLineLength) {}
  void Feed(std::string_view bytes) {
    lines_.clear();
    assembler_.Feed(bytes, lines_);
    for (const AssembledLine& line : lines_) AcceptLogLine(line, checker_, log_);
  }
  TelemetryLog Finish() {
    if (auto tail = assembler_.Finish()) AcceptLogLine(*tail, checker_, log_);
    log_.stats = checker_.stats();
    return std::move(log_);
  }

 private:
  static void AcceptLogLine(const AssembledLine& line, TelemetryChecker& checker, TelemetryLog& log);

  TelemetryChecker checker_;
  LineAssembler assembler_;
  std::vector<AssembledLine> lines_;
  TelemetryLog log_;
};

/// Feeds one log line (as cut by the assembler) to the checker.
void LogReader::AcceptLogLine(const AssembledLine& line, TelemetryChecker& checker, TelemetryLog& log) {
  if (line.oversized) {
    // The log line itself is too long: its raw part is longer than the protocol allows.
    checker.CountRefusedLine(LineError::kLength);
    return;
  }
  const std::optional<ReceivedLine> received = ParseTelemetryLogLine(line.text);
  if (!received) {
    checker.CountRefusedLine(LineError::kSyntax);
    return;
  }
  if (auto sample = checker.Accept(*received)) log.samples.push_back(*sample);
}

}  // namespace

TelemetryChecker::TelemetryChecker(TelemetryCheckerConfig config) : config_(std::move(config)) {
  config_.duplicate_window = std::max<std::size_t>(config_.duplicate_window, 1);
}

void TelemetryChecker::CountBad(LineError error) {
  ++stats_.bad_lines;
  ++stats_.bad_by_kind[LineErrorName(error)];
}

void TelemetryChecker::CountRefusedLine(LineError error) {
  ++stats_.lines;
  CountBad(error == LineError::kNone ? LineError::kSyntax : error);
}

std::optional<TimedSample> TelemetryChecker::Accept(const ReceivedLine& line) {
  ++stats_.lines;
  if (!std::isfinite(line.host_time_s)) {
    CountBad(LineError::kSyntax);
    return std::nullopt;
  }
  const ParsedLine parsed = ParseTelemetryLine(line.text);
  if (!parsed.sample) {
    CountBad(parsed.error == LineError::kNone ? LineError::kSyntax : parsed.error);
    return std::nullopt;
  }
  const TelemetrySample& sample = *parsed.sample;
  if (!config_.robot_ids.empty() &&
      std::find(config_.robot_ids.begin(), config_.robot_ids.end(), sample.robot_id) == config_.robot_ids.end()) {
    CountBad(LineError::kRobotId);
    return std::nullopt;
  }
  // A radio link may deliver a line twice; remember the last few sequence numbers per robot.
  RecentSeqs& recent = recent_[sample.robot_id];
  if (!recent.seen.insert(sample.seq).second) {
    ++stats_.duplicates;
    return std::nullopt;
  }
  recent.order.push_back(sample.seq);
  if (recent.order.size() > config_.duplicate_window) {
    recent.seen.erase(recent.order.front());
    recent.order.pop_front();
  }
  ++stats_.samples;
  return TimedSample{line.host_time_s, sample};
}

std::string FormatTelemetryLogLine(double host_time_s, std::string_view raw) {
  std::array<char, 48> stamp{};
  const int n = std::snprintf(stamp.data(), stamp.size(), "%.6f ", host_time_s);
  std::string out(stamp.data(), static_cast<std::size_t>(std::max(n, 0)));
  const std::size_t start = out.size();
  out.append(raw);
  std::replace_if(
      out.begin() + static_cast<std::ptrdiff_t>(start), out.end(), [](char c) { return c == '\n' || c == '\r'; }, '?');
  return out;
}

std::optional<ReceivedLine> ParseTelemetryLogLine(std::string_view log_line) {
  const std::size_t space = log_line.find(' ');
  if (space == std::string_view::npos || space == 0) return std::nullopt;
  double t = 0.0;
  const char* first = log_line.data();
  const char* last = first + space;
  const auto [ptr, ec] = std::from_chars(first, last, t, std::chars_format::fixed);
  if (ec != std::errc() || ptr != last || !std::isfinite(t)) return std::nullopt;
  return ReceivedLine{t, std::string(log_line.substr(space + 1))};
}

TelemetryLog ParseTelemetryLog(std::string_view content, const TelemetryCheckerConfig& config) {
  LogReader reader(config);
  // Feed in chunks so that the temporary line list stays small for a long recording.
  constexpr std::size_t kChunk = 1 << 16;
  for (std::size_t at = 0; at < content.size(); at += kChunk) reader.Feed(content.substr(at, kChunk));
  return reader.Finish();
}

TelemetryLog ReadTelemetryLog(const std::string& path, const TelemetryCheckerConfig& config) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open telemetry log");
  LogReader reader(config);
  std::string chunk(1 << 16, '\0');
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got == 0) break;
    reader.Feed(std::string_view(chunk.data(), got));
  }
  return reader.Finish();
}

TelemetryLogWriter::TelemetryLogWriter(const std::string& path, TelemetryLogWriterConfig config)
    : path_(path), config_(std::move(config)) {
  const std::filesystem::path target(path);
  std::error_code ec;
  if (target.has_parent_path()) std::filesystem::create_directories(target.parent_path(), ec);
  file_ = std::fopen(path.c_str(), "wb");
  if (file_ == nullptr)
    throw std::runtime_error(path + ": cannot open telemetry log for writing: " + std::strerror(errno));
  // The buffer is ours; the FILE's own buffer would delay writes beyond the flush interval.
  std::setvbuf(file_, nullptr, _IONBF, 0);
  last_flush_s_ = Now();
}

TelemetryLogWriter::~TelemetryLogWriter() {
  try {
    Flush();
  } catch (...) {
    // A destructor must not throw; the caller who cares calls Flush() first.
  }
  std::fclose(file_);
}

double TelemetryLogWriter::Now() const { return config_.clock ? config_.clock() : SteadySeconds(); }

void TelemetryLogWriter::Append(const ReceivedLine& line) {
  buffer_ += FormatTelemetryLogLine(line.host_time_s, line.text);
  buffer_ += '\n';
  ++lines_;
  FlushIfDue();
}

void TelemetryLogWriter::FlushIfDue() {
  if (Now() - last_flush_s_ >= config_.flush_interval_s) Flush();
}

void TelemetryLogWriter::Flush() {
  last_flush_s_ = Now();
  if (buffer_.empty()) return;
  const std::size_t written = std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  const bool ok = written == buffer_.size();
  const int error = errno;
  buffer_.erase(0, written);
  if (!ok) throw std::runtime_error(path_ + ": write failed: " + std::strerror(error));
}

}  // namespace navcal::core
