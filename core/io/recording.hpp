#pragma once

#include <cstdint>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>
#include <opencv2/videoio.hpp>

#include "core/detection/marker_tracker.hpp"
#include "core/io/frame_source.hpp"
#include "core/io/lossless_video.hpp"
#include "core/telemetry/telemetry_log.hpp"
#include "core/telemetry/telemetry_source.hpp"

namespace navcal::core {

/// A recording directory (docs/design.md), what a capture writes and `navcal evaluate` reads; it
/// holds the video, the detections or both:
///   video.mkv      lossless (FFV1 or FFVHUFF), 8-bit grey frames, in frame order
///   frames.csv     frame,t_s,exposure_s,pixels_crc32 (host time of each frame, seconds; CRC-32 of its
///                  pixels, 8 hex digits, checked on replay; empty without a video; recordings made
///                  before it have no such column)
///   detections.csv the tracker's markers per frame as it saw them: a track file (core/io/track_csv.hpp,
///                  frame,t_s,marker,px,py,width_px,height_px,area_px,peak,heading_deg,other_px,other_py)
///                  written exactly (older recordings: without other_px,other_py)
///   track_events.csv  the tracker's locks and losses: frame,t_s,event,reason,marker,px,py
///   telemetry.log  "<host time, 6 decimals> <raw line>" per received line (core/telemetry/telemetry_log.hpp)
///   meta.yaml      camera, scenario, versions (plain text, written at the start and at the end)
///   truth.csv      simulation only: frame,t_s,robot,x_mm,y_mm,theta_rad,led_px,led_py
struct RecordingMeta {
  std::string camera = "unknown";  ///< "simulated 640x480" or the device
  std::string scenario = "";       ///< scenario name (simulation) or empty
  std::string navcal_version = "0.1.0";
  int width_px = 640;  ///< frame size, pixels
  int height_px = 480;
  double fps = 25.0;        ///< nominal frame rate, Hz (for the video container)
  bool simulated = false;   ///< true: truth.csv is written
  bool video = true;        ///< write video.mkv (false: frame times and detections only, ~1000x smaller)
  bool detections = false;  ///< write detections.csv and track_events.csv (AddTracking)
  VideoCodec video_codec = VideoCodec::kFfv1;              ///< lossless either way; FFVHUFF encodes faster
  std::vector<std::pair<std::string, std::string>> extra;  ///< more "key: value" lines (values quoted)
};

/// One robot's exact state in one frame (simulation only).
struct TruthRow {
  std::int64_t frame = 0;  ///< frame index (as in frames.csv)
  double t_s = 0.0;        ///< time of the pose, seconds (mid-exposure)
  int robot = 0;           ///< robot index
  double x_mm = 0.0;       ///< axle midpoint, floor frame, mm
  double y_mm = 0.0;
  double theta_rad = 0.0;        ///< heading, radians
  std::optional<double> led_px;  ///< exact LED pixel; empty when outside the image
  std::optional<double> led_py;
};

/// One row of frames.csv.
struct FrameTiming {
  std::int64_t frame = 0;
  double t_s = 0.0;                           ///< host time of the frame, seconds
  double exposure_s = 0.0;                    ///< exposure, seconds (0 when unknown)
  std::optional<std::uint32_t> pixels_crc32;  ///< PixelChecksum of the frame as written; empty in old recordings
};

/// Parses the text of a frames.csv (a truncated last line is dropped, as a kill leaves it); throws
/// InputError naming `source`, the line and the column for a missing column or a bad value.
std::vector<FrameTiming> ParseFramesCsv(const std::string& text, const std::string& source);

/// The tracker's output per frame of `frames` (frames.csv), from the texts of a recording's
/// detections.csv and track_events.csv: one TrackedFrame a frame, in frames.csv's order, with the
/// markers and events in their files' order and t_s exactly as detections.csv wrote it. A truncated
/// last line is dropped, and so are rows of frames after frames.csv's last (a killed run). Throws
/// InputError naming the source and line for a bad value, rows out of frame order, a frame that
/// frames.csv does not have or a time that differs from its.
std::vector<TrackedFrame> ParseRecordingDetections(const std::vector<FrameTiming>& frames,
                                                   const std::string& detections_text,
                                                   const std::string& detections_source, const std::string& events_text,
                                                   const std::string& events_source);

/// Writes a recording directory as it streams in, in constant memory. Text files are flushed
/// to the kernel at least once a second, so a killed run leaves a readable prefix (the reader
/// drops a truncated last line). Frames must all have the meta's size; colour frames are
/// converted to grey. Writes video.mkv when meta.video, detections.csv and track_events.csv when
/// meta.detections; at least one of them (else std::logic_error).
class RecordingWriter {
 public:
  /// Creates `dir` (and parents); throws std::runtime_error if the video cannot be opened.
  RecordingWriter(const std::string& dir, const RecordingMeta& meta);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Appends a frame; returns its index. Without a video only its time is written, and `image` may
  /// be empty.
  std::int64_t AddFrame(const cv::Mat& image, double t_s, double exposure_s);
  /// Appends the tracker's output for frame `frame` (its index from AddFrame) at time `t_s`
  /// (recordings with detections only; otherwise throws std::logic_error).
  void AddTracking(std::int64_t frame, double t_s, const TrackingResult& tracked);
  /// Appends a received telemetry line.
  void AddTelemetry(const ReceivedLine& line);
  /// Appends a truth row (simulated recordings only; otherwise throws std::logic_error).
  void AddTruth(const TruthRow& row);
  /// Flushes the text files now.
  void Flush();
  /// Finishes the video and rewrites meta.yaml with the frame count (and `failed: true` when it
  /// runs while an exception unwinds, e.g. from the destructor). Idempotent.
  void Close();

  std::int64_t frames() const { return frames_; }

 private:
  void FlushIfDue();
  void WriteMeta(bool finished) const;

  std::string dir_;
  RecordingMeta meta_;
  std::unique_ptr<LosslessVideoWriter> video_;
  std::FILE* frames_csv_ = nullptr;
  std::FILE* truth_csv_ = nullptr;
  std::FILE* detections_csv_ = nullptr;
  std::FILE* events_csv_ = nullptr;
  std::unique_ptr<TelemetryLogWriter> telemetry_;
  std::int64_t frames_ = 0;
  double last_flush_s_ = 0.0;
  bool closed_ = false;
  bool failed_ = false;
  int uncaught_at_start_ = std::uncaught_exceptions();
};

/// A recording directory read back. Tolerates a run that was killed: a truncated last line of
/// frames.csv, truth.csv, detections.csv or track_events.csv is dropped, and frames are those
/// present in both the video and frames.csv.
class RecordingReader {
 public:
  /// Throws InputError if `dir` has no frames.csv, neither video.mkv nor detections.csv, or a
  /// complete line is malformed.
  explicit RecordingReader(const std::string& dir);

  /// True when the recording has its video (video.mkv).
  bool has_video() const { return has_video_; }
  /// True when the recording has the tracker's output (detections.csv).
  bool has_detections() const { return has_detections_; }
  const std::vector<FrameTiming>& frames() const { return frames_; }
  /// truth.csv rows (empty for a real recording).
  const std::vector<TruthRow>& truth() const { return truth_; }
  /// The raw text of meta.yaml.
  const std::string& meta_text() const { return meta_text_; }
  /// telemetry.log parsed and checked (empty if absent).
  TelemetryLog ReadTelemetry(const TelemetryCheckerConfig& config = {}) const;
  /// The frames as a FrameSource (grey CV_8UC1, t_s from frames.csv). A frame whose pixels do not
  /// match its pixels_crc32 is skipped and counted in corrupt_frames().
  /// Throws InputError if the recording has no video.
  std::unique_ptr<FrameSource> OpenFrames() const;
  /// detections.csv and track_events.csv as ParseRecordingDetections reads them; throws InputError
  /// if the recording has none, naming the file and line of a bad row.
  std::vector<TrackedFrame> ReadTracking() const;

 private:
  std::string dir_;
  bool has_video_ = false;
  bool has_detections_ = false;
  std::vector<FrameTiming> frames_;
  std::vector<TruthRow> truth_;
  std::string meta_text_;
};

}  // namespace navcal::core
