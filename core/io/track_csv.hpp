#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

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
};

/// The track file's header line (without the newline).
inline constexpr const char* kTrackCsvHeader = "frame,t_s,marker,px,py,width_px,height_px,area_px,peak,heading_deg";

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
/// sizes 0..1e5 pixels, |heading_deg| <= 360, whole numbers where the column counts.
std::vector<TrackRow> ReadTrackCsv(const std::string& path);
/// The same for the text of a track file; `source` names it in messages.
std::vector<TrackRow> ParseTrackCsv(const std::string& text, const std::string& source);

}  // namespace navcal::core
