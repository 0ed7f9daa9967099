#include "tools/pipeline/live_view.hpp"

#include <cmath>

#include <opencv2/imgproc.hpp>

namespace navcal::tools {

namespace {

std::vector<cv::Point> FixedPoints(const std::vector<Eigen::Vector2d>& px, int shift) {
  std::vector<cv::Point> out;
  out.reserve(px.size());
  const double scale = static_cast<double>(1 << shift);
  for (const auto& p : px)
    out.emplace_back(static_cast<int>(std::lround(p.x() * scale)), static_cast<int>(std::lround(p.y() * scale)));
  return out;
}

}  // namespace

cv::Mat DrawLiveView(const cv::Mat& image, const LiveViewData& data) {
  cv::Mat view;
  if (image.channels() == 1) {
    cv::cvtColor(image, view, cv::COLOR_GRAY2BGR);
  } else {
    view = image.clone();
  }
  constexpr int kShift = 4;  // sub-pixel polylines (fixed point, 1/16 px)
  const cv::Scalar kYellow(0, 255, 255), kBlue(255, 0, 0), kRed(0, 0, 255), kGreen(0, 255, 0);
  // Crisp 8-connected lines (no anti-aliasing): the colours stay pure, which --view-out checks rely on.
  if (data.field_px.size() >= 2) {
    cv::polylines(view, std::vector<std::vector<cv::Point>>{FixedPoints(data.field_px, kShift)}, true, kYellow, 1,
                  cv::LINE_8, kShift);
  }
  if (data.camera_px.size() >= 2) {
    cv::polylines(view, std::vector<std::vector<cv::Point>>{FixedPoints(data.camera_px, kShift)}, false, kBlue, 3,
                  cv::LINE_8, kShift);
  }
  if (data.odometry_px.size() >= 2) {
    cv::polylines(view, std::vector<std::vector<cv::Point>>{FixedPoints(data.odometry_px, kShift)}, false, kRed, 1,
                  cv::LINE_8, kShift);
  }
  if (data.marker_px) {
    const auto c = FixedPoints({*data.marker_px}, kShift).front();
    cv::circle(view, c, 8 << kShift, kGreen, 2, cv::LINE_8, kShift);
  }
  for (const auto& [at, label] : data.labels) {
    const cv::Point c(static_cast<int>(std::lround(at.x())) + 10, static_cast<int>(std::lround(at.y())) - 10);
    cv::putText(view, label, c, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(view, label, c, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  }
  int y = 18;
  for (const auto& line : data.text) {
    cv::putText(view, line, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
    cv::putText(view, line, {8, y}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
    y += 18;
  }
  return view;
}

}  // namespace navcal::tools
