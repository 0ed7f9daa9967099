#pragma once

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>

namespace navcal::tools {

/// What the overlay shows (as in the source experiment's video).
struct LiveViewData {
  std::vector<Eigen::Vector2d> field_px;     ///< the field outline (calibrated hull), pixels
  std::vector<Eigen::Vector2d> camera_px;    ///< camera trail, pixels (blue)
  std::vector<Eigen::Vector2d> odometry_px;  ///< odometry trail, pixels (red)
  std::optional<Eigen::Vector2d> marker_px;  ///< the marker detected in this frame (green ring)
  std::vector<std::string> text;             ///< lines drawn at the top left
  /// Several robots: every tracked marker with its label ("robot 2" once its track is matched to
  /// a telemetry stream, "track 5" before), drawn beside it.
  std::vector<std::pair<Eigen::Vector2d, std::string>> labels;
};

/// Draws the overlay on a BGR copy of `image`: field outline yellow (1 px), camera trail blue
/// (3 px), odometry trail red (1 px, on top), the marker as a green ring of radius 8 px, text white.
cv::Mat DrawLiveView(const cv::Mat& image, const LiveViewData& data);

}  // namespace navcal::tools
