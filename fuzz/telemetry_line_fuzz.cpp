// Fuzz target: one telemetry line (core/telemetry/telemetry_protocol.hpp) and the same bytes as a
// whole telemetry.log (core/telemetry/telemetry_log.hpp). Neither may throw; an accepted sample
// must format back to a line that parses to the same sample; every line is counted once.
#include <string_view>

#include "core/telemetry/telemetry_log.hpp"
#include "core/telemetry/telemetry_protocol.hpp"
#include "fuzz/fuzz_check.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace navcal;
  const std::string text = fuzz::Text(data, size);
  const core::ParsedLine parsed = core::ParseTelemetryLine(text);
  fuzz::Check(parsed.sample.has_value() == (parsed.error == core::LineError::kNone), "sample xor error");
  if (parsed.sample) {
    const core::ParsedLine again = core::ParseTelemetryLine(core::FormatTelemetryLine(*parsed.sample));
    fuzz::Check(again.sample && *again.sample == *parsed.sample, "format/parse round trip");
  }
  const core::TelemetryLog log = core::ParseTelemetryLog(text);
  const core::TelemetryStats& s = log.stats;
  std::int64_t by_kind = 0;
  for (const auto& [kind, count] : s.bad_by_kind) by_kind += count;
  fuzz::Check(by_kind == s.bad_lines, "bad_by_kind sums to bad_lines");
  fuzz::Check(s.lines == s.samples + s.bad_lines + s.duplicates, "every line counted once");
  fuzz::Check(static_cast<std::int64_t>(log.samples.size()) == s.samples, "samples counted");
  for (const auto& sample : log.samples) fuzz::CheckFinite(sample.host_time_s, "host time");
  return 0;
}
