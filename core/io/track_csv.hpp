#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/csv.hpp"
#include "core/detection/marker_tracker.hpp"

namespace navcal::core {

/// One row of a track file (docs/design.md): one marker in one frame.
struct TrackRow {
  std::int64_t frame = 0;  ///< 0-based index of the frame in source order
  double t_s = 0.0;        ///< frame time, seconds
  int marker = 0;          ///< track id, 1-based
  double px = 0.0;         ///< centre, pixels (OpenCV convention)
  double py = 0.0;
  int width_px = 0;
  int height_px = 0;
  int area_px = 0;
  int peak = 0;                       ///< brightest grey level
  std::optional<double> heading_deg;  ///< two-LED markers: image-frame heading, degrees (x right, y down)
  std::optional<double> other_px;     ///< two-LED markers: the other LED's centre, pixels (empty for one LED)
  std::optional<double> other_py;
};

/// The track file's header line (without the newline).
/// Files written before two-LED markers kept their other LED have no other_px,other_py; they read.
inline constexpr const char* kTrackCsvHeader =
    "frame,t_s,marker,px,py,width_px,height_px,area_px,peak,heading_deg,other_px,other_py";

/// How a track file writes its numbers.
enum class TrackCsvPrecision {
  kFixed,  ///< t_s to 6 decimals, pixels to 4, heading to 3 (`navcal detect --out`)
  kExact,  ///< the shortest text that reads back to the same double (a recording's detections.csv)
};

/// The row of one tracked marker in one frame.
TrackRow MakeTrackRow(std::int64_t frame, double t_s, const TrackedMarker& marker);
/// The tracked marker of a row (what a track file keeps of it: no flux, contrast or score; of the
/// other LED its centre alone).
TrackedMarker MarkerOfRow(const TrackRow& row);
/// One line of a track file, with its newline.
std::string FormatTrackRow(const TrackRow& row, TrackCsvPrecision precision = TrackCsvPrecision::kFixed);

/// Collects rows in memory and writes the file atomically at the end (never a partial file).
class TrackCsvWriter {
 public:
  void Add(const TrackRow& row);
  void Add(std::int64_t frame, double t_s, const TrackedMarker& marker);
  std::size_t rows() const { return rows_; }
  /// The whole file: header and rows.
  std::string Text() const;
  /// Writes Text() through core::WriteFileAtomic.
  void Write(const std::string& path) const;

 private:
  std::string body_;
  std::size_t rows_ = 0;
};

/// Reads a track file; throws InputError naming the file, line and column, also for a value
/// beyond its range (docs/reliability.md): frame 0..1e12, |t_s| <= 1e10, |px|, |py| <= 1e5,
/// sizes 0..1e5 pixels, |heading_deg| <= 360, whole numbers where the column counts. `tail`:
/// kDropUnended for a file a kill may have cut (a recording's detections.csv).
std::vector<TrackRow> ReadTrackCsv(const std::string& path, CsvTail tail = CsvTail::kWhole);
/// The rows of a track file already read as CSV, one per table row (row i is at t.LineOf(i)).
std::vector<TrackRow> TrackRowsOf(const CsvTable& t);
/// The same for the text of a track file; `source` names it in messages.
std::vector<TrackRow> ParseTrackCsv(const std::string& text, const std::string& source, CsvTail tail = CsvTail::kWhole);

/// The header of a track-events file (a recording's track_events.csv): the tracker's locks and
/// losses, one a line; `event` is lock or loss, `reason` one of ReasonName's, px,py where the
/// track was locked or last seen. Numbers are written exactly (TrackCsvPrecision::kExact).
inline constexpr const char* kTrackEventsCsvHeader = "frame,t_s,event,reason,marker,px,py";
/// One line of a track-events file, with its newline.
std::string FormatTrackEvent(const TrackEvent& event);
/// Parses a track-events file; throws InputError naming `source`, the line and the column (an
/// unknown event or reason, a value out of the track file's ranges).
std::vector<TrackEvent> ParseTrackEvents(const std::string& text, const std::string& source,
                                         CsvTail tail = CsvTail::kWhole);
/// The events of a track-events file already read as CSV, one per table row.
std::vector<TrackEvent> TrackEventsOf(const CsvTable& t);
/// The same for a file.
std::vector<TrackEvent> ReadTrackEvents(const std::string& path, CsvTail tail = CsvTail::kWhole);

}  // namespace navcal::core
