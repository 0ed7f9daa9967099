#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <opencv2/core/mat.hpp>

namespace navcal::core {

/// The lossless codecs a recording's video.mkv can hold. Both store 8-bit grey (GRAY8) exactly
/// and are read by any FFmpeg-based player, OpenCV included.
enum class VideoCodec {
  kFfv1,     ///< FFV1 (RFC 9043): the smaller file (~2.2:1 on sensor noise), ~8 ms per 640x480 frame
  kFfvhuff,  ///< FFmpeg's Huffyuv: ~20% larger, ~10x faster to encode (simulated runs; tests/bench/video_bench)
};

/// CRC-32 (IEEE 802.3, as zlib's crc32) of an image's pixel bytes, row by row without padding:
/// what frames.csv stores per frame so that a replay knows a frame decoded from a damaged video.
std::uint32_t PixelChecksum(const cv::Mat& image);

/// "ffv1" or "ffvhuff".
std::string VideoCodecName(VideoCodec codec);

/// Writes 8-bit grey frames to a Matroska file through libavformat/libavcodec directly (OpenCV's
/// writer cannot be told to keep GRAY8 for Huffyuv, nor to bound the muxer's buffering).
/// Single-threaded and bit-exact: the same frames give the same file. Clusters close every
/// second and Flush() hands them to the kernel, so a killed writer leaves a readable prefix.
class LosslessVideoWriter {
 public:
  /// Throws std::runtime_error naming `path` if the file or the encoder cannot be opened.
  LosslessVideoWriter(const std::string& path, int width_px, int height_px, double fps, VideoCodec codec);
  ~LosslessVideoWriter();
  LosslessVideoWriter(const LosslessVideoWriter&) = delete;
  LosslessVideoWriter& operator=(const LosslessVideoWriter&) = delete;

  /// Appends a CV_8UC1 frame of the writer's size.
  void Write(const cv::Mat& grey);
  /// Hands what the muxer has finished to the kernel.
  void Flush();
  /// Drains the encoder and writes the file's index. Idempotent.
  void Close();

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace navcal::core
