#include "core/io/track_csv.hpp"

#include <cmath>
#include <cstdio>

#include "core/base/atomic_file.hpp"
#include "core/base/csv.hpp"
#include "core/base/error.hpp"
#include "core/base/input_limits.hpp"

namespace navcal::core {

void TrackCsvWriter::Add(const TrackRow& r) {
  char line[256];
  const int n =
      std::snprintf(line, sizeof(line), "%lld,%.6f,%d,%.4f,%.4f,%d,%d,%d,%d,", static_cast<long long>(r.frame), r.t_s,
                    r.marker, r.px, r.py, r.width_px, r.height_px, r.area_px, r.peak);
  body_.append(line, static_cast<std::size_t>(n));
  if (r.heading_deg) {
    const int m = std::snprintf(line, sizeof(line), "%.3f", *r.heading_deg);
    body_.append(line, static_cast<std::size_t>(m));
  }
  body_ += '\n';
  ++rows_;
}

void TrackCsvWriter::Add(std::int64_t frame, double t_s, const TrackedMarker& m) {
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
  Add(row);
}

std::string TrackCsvWriter::Text() const { return std::string(kTrackCsvHeader) + "\n" + body_; }

void TrackCsvWriter::Write(const std::string& path) const { WriteFileAtomic(path, Text()); }

namespace {

std::vector<TrackRow> RowsOf(const CsvTable& t) {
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
    rows.push_back(r);
  }
  return rows;
}

}  // namespace

std::vector<TrackRow> ReadTrackCsv(const std::string& path) { return RowsOf(CsvTable::Read(path)); }

std::vector<TrackRow> ParseTrackCsv(const std::string& text, const std::string& source) {
  return RowsOf(CsvTable::Parse(text, source));
}

}  // namespace navcal::core
