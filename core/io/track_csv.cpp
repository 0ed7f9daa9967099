#include "core/io/track_csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/base/input_limits.hpp"

namespace navcal::core {

namespace {

// The shortest text that std::from_chars (the CSV reader's parser) reads back to `value` exactly.
void AppendExact(std::string& out, double value) {
  char text[32];
  const auto [end, ec] = std::to_chars(text, text + sizeof(text), value);
  out.append(text, end);
}

void AppendFixed(std::string& out, const char* format, double value) {
  char text[64];
  const int n = std::snprintf(text, sizeof(text), format, value);
  out.append(text, static_cast<std::size_t>(n));
}

void AppendInteger(std::string& out, std::int64_t value) {
  char text[24];
  const auto [end, ec] = std::to_chars(text, text + sizeof(text), value);
  out.append(text, end);
}

}  // namespace

TrackRow MakeTrackRow(std::int64_t frame, double t_s, const TrackedMarker& m) {
  TrackRow row;
  row.frame = frame;
  row.t_s = t_s;
  row.marker = m.id;
  row.px = m.led.px;
  row.py = m.led.py;
  row.width_px = m.led.width_px;
  row.height_px = m.led.height_px;
  row.area_px = m.led.area_px;
  row.peak = m.led.peak;
  if (m.heading_rad) row.heading_deg = *m.heading_rad * 180.0 / M_PI;
  if (m.other_led) row.other_px = m.other_led->px, row.other_py = m.other_led->py;
  return row;
}

TrackedMarker MarkerOfRow(const TrackRow& row) {
  TrackedMarker m;
  m.id = row.marker;
  m.led.px = row.px;
  m.led.py = row.py;
  m.led.width_px = row.width_px;
  m.led.height_px = row.height_px;
  m.led.area_px = row.area_px;
  m.led.peak = row.peak;
  if (row.heading_deg) m.heading_rad = *row.heading_deg * M_PI / 180.0;
  if (row.other_px && row.other_py) {
    m.other_led = Marker{};
    m.other_led->px = *row.other_px;
    m.other_led->py = *row.other_py;
  }
  return m;
}

std::string FormatTrackRow(const TrackRow& r, TrackCsvPrecision precision) {
  const bool exact = precision == TrackCsvPrecision::kExact;
  std::string line;
  line.reserve(96);
  auto number = [&](double value, const char* fixed) {
    exact ? AppendExact(line, value) : AppendFixed(line, fixed, value);
    line += ',';
  };
  AppendInteger(line, r.frame);
  line += ',';
  number(r.t_s, "%.6f");
  AppendInteger(line, r.marker);
  line += ',';
  number(r.px, "%.4f");
  number(r.py, "%.4f");
  for (const int v : {r.width_px, r.height_px, r.area_px, r.peak}) {
    AppendInteger(line, v);
    line += ',';
  }
  if (r.heading_deg) exact ? AppendExact(line, *r.heading_deg) : AppendFixed(line, "%.3f", *r.heading_deg);
  for (const auto& v : {r.other_px, r.other_py}) {
    line += ',';
    if (v) exact ? AppendExact(line, *v) : AppendFixed(line, "%.4f", *v);
  }
  line += '\n';
  return line;
}

void TrackCsvWriter::Add(const TrackRow& r) {
  body_ += FormatTrackRow(r);
  ++rows_;
}

void TrackCsvWriter::Add(std::int64_t frame, double t_s, const TrackedMarker& m) { Add(MakeTrackRow(frame, t_s, m)); }

std::string TrackCsvWriter::Text() const { return std::string(kTrackCsvHeader) + "\n" + body_; }

void TrackCsvWriter::Write(const std::string& path) const { WriteFileAtomic(path, Text()); }

std::vector<TrackRow> TrackRowsOf(const CsvTable& t) {
  const auto c_frame = t.RequireColumn("frame");
  const auto c_t = t.RequireColumn("t_s");
  const auto c_marker = t.RequireColumn("marker");
  const auto c_px = t.RequireColumn("px");
  const auto c_py = t.RequireColumn("py");
  const auto c_w = t.RequireColumn("width_px");
  const auto c_h = t.RequireColumn("height_px");
  const auto c_a = t.RequireColumn("area_px");
  const auto c_peak = t.FindColumn("peak");
  const auto c_heading = t.FindColumn("heading_deg");
  const auto c_other_px = t.FindColumn("other_px");  // absent from files written before two-LED floor headings
  const auto c_other_py = t.FindColumn("other_py");
  constexpr double kPx = InputLimits::kPixel, kTime = InputLimits::kTimeS;
  // Sizes and areas are pixel counts of one frame: at most kPixel wide, kPixel^2 in area, which
  // fits an int only up to 46,340 squared; an area beyond 2^31 - 1 is refused as out of range.
  constexpr std::int64_t kSize = static_cast<std::int64_t>(kPx), kArea = 2'147'483'647, kMarker = 1'000'000;
  std::vector<TrackRow> rows;
  rows.reserve(t.rows());
  for (std::size_t i = 0; i < t.rows(); ++i) {
    TrackRow r;
    r.frame = t.Integer(i, c_frame, 0, InputLimits::kCount);
    r.t_s = t.Number(i, c_t, -kTime, kTime);
    r.marker = static_cast<int>(t.Integer(i, c_marker, 0, kMarker));
    r.px = t.Number(i, c_px, -kPx, kPx);
    r.py = t.Number(i, c_py, -kPx, kPx);
    r.width_px = static_cast<int>(t.Integer(i, c_w, 0, kSize));
    r.height_px = static_cast<int>(t.Integer(i, c_h, 0, kSize));
    r.area_px = static_cast<int>(t.Integer(i, c_a, 0, kArea));
    if (c_peak) r.peak = static_cast<int>(t.Integer(i, *c_peak, 0, 65535));
    if (c_heading && !t.Field(i, *c_heading).empty()) r.heading_deg = t.Number(i, *c_heading, -360.0, 360.0);
    if (c_other_px && c_other_py && !t.Field(i, *c_other_px).empty() && !t.Field(i, *c_other_py).empty()) {
      r.other_px = t.Number(i, *c_other_px, -kPx, kPx);
      r.other_py = t.Number(i, *c_other_py, -kPx, kPx);
    }
    rows.push_back(r);
  }
  return rows;
}

std::vector<TrackRow> ReadTrackCsv(const std::string& path, CsvTail tail) {
  return TrackRowsOf(CsvTable::Read(path, tail));
}

std::vector<TrackRow> ParseTrackCsv(const std::string& text, const std::string& source, CsvTail tail) {
  return TrackRowsOf(CsvTable::Parse(text, source, tail));
}

std::string FormatTrackEvent(const TrackEvent& e) {
  std::string line;
  line.reserve(80);
  AppendInteger(line, e.frame);
  line += ',';
  AppendExact(line, e.t_s);
  line += e.kind == TrackEvent::Kind::kLock ? ",lock," : ",loss,";
  line += ReasonName(e.reason);
  line += ',';
  AppendInteger(line, e.id);
  line += ',';
  AppendExact(line, e.px);
  line += ',';
  AppendExact(line, e.py);
  line += '\n';
  return line;
}

std::vector<TrackEvent> TrackEventsOf(const CsvTable& t) {
  const auto c_frame = t.RequireColumn("frame");
  const auto c_t = t.RequireColumn("t_s");
  const auto c_event = t.RequireColumn("event");
  const auto c_reason = t.RequireColumn("reason");
  const auto c_marker = t.RequireColumn("marker");
  const auto c_px = t.RequireColumn("px");
  const auto c_py = t.RequireColumn("py");
  constexpr double kPx = InputLimits::kPixel, kTime = InputLimits::kTimeS;
  constexpr TrackEvent::Reason kReasons[] = {TrackEvent::Reason::kNewMarker, TrackEvent::Reason::kJump,
                                             TrackEvent::Reason::kOcclusion};
  auto bad = [&t](std::size_t i, std::size_t column, const std::string& expected) {
    return InputError(t.source() + ":" + std::to_string(t.LineOf(i)) + ": column '" + t.header()[column] + "': '" +
                      t.Field(i, column) + "' is not " + expected);
  };
  std::vector<TrackEvent> events;
  events.reserve(t.rows());
  for (std::size_t i = 0; i < t.rows(); ++i) {
    TrackEvent e;
    e.frame = t.Integer(i, c_frame, 0, InputLimits::kCount);
    e.t_s = t.Number(i, c_t, -kTime, kTime);
    const std::string& kind = t.Field(i, c_event);
    if (kind == "lock") {
      e.kind = TrackEvent::Kind::kLock;
    } else if (kind == "loss") {
      e.kind = TrackEvent::Kind::kLoss;
    } else {
      throw bad(i, c_event, "lock or loss");
    }
    const std::string& reason = t.Field(i, c_reason);
    bool known = false;
    for (const auto r : kReasons) {
      if (reason == ReasonName(r)) {
        e.reason = r;
        known = true;
      }
    }
    if (!known) throw bad(i, c_reason, "new marker, jump or occlusion");
    e.id = static_cast<int>(t.Integer(i, c_marker, 0, 1'000'000));
    e.px = t.Number(i, c_px, -kPx, kPx);
    e.py = t.Number(i, c_py, -kPx, kPx);
    events.push_back(e);
  }
  return events;
}

std::vector<TrackEvent> ParseTrackEvents(const std::string& text, const std::string& source, CsvTail tail) {
  return TrackEventsOf(CsvTable::Parse(text, source, tail));
}

std::vector<TrackEvent> ReadTrackEvents(const std::string& path, CsvTail tail) {
  return TrackEventsOf(CsvTable::Read(path, tail));
}

}  // namespace navcal::core
