#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>

namespace navcal::core {

/// One camera frame: an 8-bit image (grey or BGR), its time and its index in source order.
struct Frame {
  cv::Mat image;
  double t_s = 0.0;        ///< seconds: host time for cameras, index / fps or frames.csv for files
  std::int64_t index = 0;  ///< 0-based index in source order
};

/// Where frames come from: the simulated camera, a video file, a camera device, an image
/// sequence. Real and simulated runs go through this one interface.
class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// The next frame, or nullopt at the end of the source.
  virtual std::optional<Frame> Next() = 0;
  /// Frames that could not be decoded and were skipped so far.
  virtual std::int64_t corrupt_frames() const { return 0; }
  /// A short description for logs ("video.mkv", "camera 0").
  virtual std::string Describe() const = 0;
};

}  // namespace navcal::core
