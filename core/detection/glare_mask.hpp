#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include <opencv2/core/mat.hpp>

namespace navcal::core {

/// Parameters of the learned static glare mask.
struct GlareMaskConfig {
  double min_bright_fraction = 0.8;  ///< a pixel bright in at least this fraction of the learning frames is glare
  int dilate_px = 2;                 ///< the mask grows by this many pixels (a glare halo flickers at its edge)

  /// Throws InputError naming the first bad field and its value.
  void Validate() const;
};

/// Bright spots that do not move (reflections of lamps, shiny floor patches), learned over the first
/// frames of a run and then suppressed: the detector treats masked pixels as dark. Stored as sorted
/// runs per row, so the detector only looks at it when it meets a bright run.
/// The robot must move (or be out of view) while the mask is learned: a still LED is masked too.
class GlareMask {
 public:
  /// Throws InputError if the config is invalid.
  explicit GlareMask(GlareMaskConfig config = {});

  /// Accumulates one grey frame (CV_8UC1): pixels >= threshold count as bright. All frames must
  /// have the same size; throws InputError otherwise.
  void Learn(const cv::Mat& grey, int threshold);
  /// Builds the mask from the frames learned so far (can be called again after more Learn calls).
  void Finish();

  /// Inclusive column intervals [x0, x1] masked in row y, sorted; empty for rows outside the frame.
  const std::vector<std::pair<int, int>>& RowIntervals(int y) const;
  bool Contains(int x, int y) const;
  /// Number of masked pixels.
  std::int64_t masked_pixels() const { return masked_pixels_; }
  int learned_frames() const { return frames_; }

 private:
  void BuildFrom(const cv::Mat& mask8);

  GlareMaskConfig config_;
  cv::Mat counts_;  // CV_16UC1, frames in which each pixel was bright
  int frames_ = 0;
  std::vector<std::vector<std::pair<int, int>>> rows_;
  std::int64_t masked_pixels_ = 0;
};

}  // namespace navcal::core
