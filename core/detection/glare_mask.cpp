#include "core/detection/glare_mask.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "core/base/error.hpp"

namespace navcal::core {
namespace {
const std::vector<std::pair<int, int>> kNoIntervals;
}  // namespace

void GlareMaskConfig::Validate() const {
  if (!(min_bright_fraction > 0.0 && min_bright_fraction <= 1.0)) {
    std::ostringstream message;
    message << "glare mask: min_bright_fraction (0..1] = " << min_bright_fraction << " is out of range";
    throw InputError(message.str());
  }
  if (dilate_px < 0 || dilate_px > 64) {
    throw InputError("glare mask: dilate_px (0..64) = " + std::to_string(dilate_px) + " is out of range");
  }
}

GlareMask::GlareMask(GlareMaskConfig config) : config_(config) { config_.Validate(); }

void GlareMask::Learn(const cv::Mat& grey, int threshold) {
  if (grey.empty() || grey.type() != CV_8UC1) throw InputError("glare mask: frames must be 8-bit grey");
  if (frames_ == 0) {
    counts_ = cv::Mat::zeros(grey.size(), CV_16UC1);
  } else if (grey.size() != counts_.size()) {
    throw InputError("glare mask: frame size changed from " + std::to_string(counts_.cols) + "x" +
                     std::to_string(counts_.rows) + " to " + std::to_string(grey.cols) + "x" +
                     std::to_string(grey.rows));
  }
  if (frames_ >= 65535) return;  // the 16-bit counters are full; the mask is well learned by then
  cv::Mat bright;
  cv::compare(grey, cv::Scalar(threshold), bright, cv::CMP_GE);
  cv::add(counts_, cv::Scalar(1), counts_, bright);
  ++frames_;
}

void GlareMask::Finish() {
  if (frames_ == 0) {
    rows_.clear();
    masked_pixels_ = 0;
    return;
  }
  const double needed = std::max(1.0, std::ceil(config_.min_bright_fraction * frames_));
  cv::Mat mask;
  cv::compare(counts_, cv::Scalar(needed), mask, cv::CMP_GE);
  if (config_.dilate_px > 0) {
    const int k = 2 * config_.dilate_px + 1;
    cv::dilate(mask, mask, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  }
  BuildFrom(mask);
}

void GlareMask::BuildFrom(const cv::Mat& mask8) {
  rows_.assign(static_cast<std::size_t>(mask8.rows), {});
  masked_pixels_ = 0;
  for (int y = 0; y < mask8.rows; ++y) {
    const std::uint8_t* row = mask8.ptr<std::uint8_t>(y);
    auto& intervals = rows_[static_cast<std::size_t>(y)];
    int x = 0;
    while (x < mask8.cols) {
      while (x < mask8.cols && row[x] == 0) ++x;
      if (x >= mask8.cols) break;
      const int start = x;
      while (x < mask8.cols && row[x] != 0) ++x;
      intervals.emplace_back(start, x - 1);
      masked_pixels_ += x - start;
    }
  }
}

const std::vector<std::pair<int, int>>& GlareMask::RowIntervals(int y) const {
  if (y < 0 || y >= static_cast<int>(rows_.size())) return kNoIntervals;
  return rows_[static_cast<std::size_t>(y)];
}

bool GlareMask::Contains(int x, int y) const {
  for (const auto& [x0, x1] : RowIntervals(y)) {
    if (x < x0) return false;
    if (x <= x1) return true;
  }
  return false;
}

}  // namespace navcal::core
