#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/videoio.hpp>

#include "core/io/frame_source.hpp"

namespace navcal::core {

/// A video file read with cv::VideoCapture.
struct VideoFileConfig {
  std::string path;           ///< the video file
  double fps = 0.0;           ///< frames per second for t_s = index / fps; 0 = the file's rate (25 if it has none)
  std::string frames_csv;     ///< frame times (columns frame,t_s); empty = "frames.csv" beside the video if it exists
  int max_failed_reads = 25;  ///< consecutive undecodable frames before the rest of the file counts as gone
};

/// Opens `path` with OpenCV's FFmpeg backend only (no GStreamer fallback, which probes an
/// unreadable file with pipelines that leak) and silences FFmpeg's own log, whose lines ("File
/// ended prematurely" on a cut video) would stand beside navcal's one-line errors: what they say,
/// navcal counts and reports itself. False when it cannot be opened.
bool OpenVideoCapture(cv::VideoCapture& capture, const std::string& path);

/// Frames of a video file. t_s comes from frames.csv when there is one, otherwise index / fps.
/// A frame that fails to decode before the file's frame count is skipped and counted.
class VideoFileSource : public FrameSource {
 public:
  /// Throws InputError if the file is missing or not a readable video, or frames.csv is bad.
  explicit VideoFileSource(VideoFileConfig config);
  std::optional<Frame> Next() override;
  std::int64_t corrupt_frames() const override { return corrupt_; }
  std::string Describe() const override { return config_.path; }
  double fps() const { return fps_; }
  /// Frame count the container reports (0 if unknown).
  std::int64_t frame_count() const { return frame_count_; }

 private:
  VideoFileConfig config_;
  cv::VideoCapture capture_;
  double fps_ = 25.0;
  std::int64_t frame_count_ = 0;
  std::int64_t index_ = 0;
  std::int64_t corrupt_ = 0;
  std::unordered_map<std::int64_t, double> times_;  // from frames.csv
  std::string times_source_;
};

/// A camera device opened with cv::VideoCapture and the settings asked for.
struct CameraConfig {
  std::string device = "0";        ///< a device index ("0") or path ("/dev/video2")
  int width_px = 0;                ///< requested frame width; 0 = the device's default
  int height_px = 0;               ///< requested frame height; 0 = the device's default
  double fps = 0.0;                ///< requested rate; 0 = default
  std::optional<double> exposure;  ///< backend units (V4L2: 100 us steps); set = manual exposure
  std::optional<double> gain;      ///< backend units
  int max_failed_reads = 50;       ///< consecutive failed grabs before the camera counts as gone
  std::int64_t max_frames = 0;     ///< stop after this many frames; 0 = until the device stops
};

/// Live frames with the host time (steady clock, seconds since the camera was opened).
class CameraSource : public FrameSource {
 public:
  /// Throws InputError if the device cannot be opened.
  explicit CameraSource(CameraConfig config);
  std::optional<Frame> Next() override;
  std::int64_t corrupt_frames() const override { return corrupt_; }
  std::string Describe() const override { return "camera " + config_.device; }
  /// One line per setting the backend did not take ("camera 0: width 1920 not supported, got 640").
  const std::vector<std::string>& warnings() const { return warnings_; }

 private:
  CameraConfig config_;
  cv::VideoCapture capture_;
  std::chrono::steady_clock::time_point start_;
  std::int64_t index_ = 0;
  std::int64_t corrupt_ = 0;
  std::vector<std::string> warnings_;
};

/// An image sequence given by a glob ("shots/*.png").
struct ImageSequenceConfig {
  std::string pattern;  ///< shell glob; the matches are sorted by name (byte order)
  double fps = 25.0;    ///< t_s = index / fps
};

/// Image files in name order; a file that cannot be decoded is skipped and counted, and keeps its
/// index (frame numbers always match positions in the sorted list).
class ImageSequenceSource : public FrameSource {
 public:
  /// Throws InputError if nothing matches the pattern.
  explicit ImageSequenceSource(ImageSequenceConfig config);
  std::optional<Frame> Next() override;
  std::int64_t corrupt_frames() const override { return corrupt_; }
  std::string Describe() const override { return config_.pattern; }
  const std::vector<std::string>& files() const { return files_; }

 private:
  ImageSequenceConfig config_;
  std::vector<std::string> files_;
  std::size_t next_ = 0;
  std::int64_t corrupt_ = 0;
};

/// Reads a frames.csv (columns frame,t_s) into frame -> t_s; throws InputError naming file and line.
std::unordered_map<std::int64_t, double> ReadFrameTimes(const std::string& path);

}  // namespace navcal::core
