// core::CameraTracker: frames with one LED in, the floor track out. The frames come from this
// file's own drawing (a saturated disc with a soft edge on a dim noisy floor), the calibration is a
// known affine map, so every expected floor point is computed by hand.
#include "core/evaluation/camera_track.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/calibration/floor_calibration.hpp"

namespace navcal::core {
namespace {

constexpr double kMetresPerPixel = 0.0035;  // the paper's rig: about 3.5 mm a pixel

Eigen::Vector2d AffineFloor(const Eigen::Vector2d& px) {
  return kMetresPerPixel * Eigen::Vector2d(px.x() + 0.02 * px.y(), px.y()) + Eigen::Vector2d(0.2, 0.1);
}

FloorModel AffineModel() {
  std::vector<ReferencePoint> points;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector2d px(40 + 110.0 * i, 40 + 130.0 * j);
      points.push_back({std::to_string(points.size() + 1), px, AffineFloor(px)});
    }
  return FitPolynomialOrder(points, 1).model;
}

// A 640 x 480 frame: floor grey 40 with noise sigma 2, an LED of radius 4 px at `centre`,
// drawn at 16x sub-pixel precision and saturated.
cv::Mat LedFrame(const Eigen::Vector2d& centre, std::mt19937& rng) {
  cv::Mat image(480, 640, CV_8UC1);
  std::normal_distribution<double> noise(40.0, 2.0);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) image.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(noise(rng));
  const cv::Point c(static_cast<int>(std::lround(centre.x() * 16)), static_cast<int>(std::lround(centre.y() * 16)));
  cv::circle(image, c, 4 * 16, cv::Scalar(255), cv::FILLED, cv::LINE_AA, 4);
  return image;
}

TEST(CameraTrack, AMovingLedBecomesTheFloorTrackAtTheFrameTimes) {
  std::mt19937 rng(5);
  const FloorModel model = AffineModel();
  CameraTracker tracker(model, {}, CameraTrackConfig{});
  std::vector<Eigen::Vector2d> centres;
  for (int k = 0; k < 60; ++k) {
    const Eigen::Vector2d centre(150.0 + 3.3 * k, 200.0 + 1.7 * k);  // ~3.7 px a frame
    centres.push_back(centre);
    tracker.Process(Frame{LedFrame(centre, rng), 0.04 * k, k});
  }
  const CameraTrack track = tracker.Finish();
  EXPECT_EQ(track.frames, 60);
  ASSERT_GE(track.points.size(), 58u);  // at most the first frames before the tracker locks
  ASSERT_EQ(track.track.size(), track.points.size());
  for (const TrackPoint& p : track.points) {
    const Eigen::Vector2d expected = AffineFloor(centres[static_cast<std::size_t>(p.frame)]);
    EXPECT_DOUBLE_EQ(p.t_s, 0.04 * static_cast<double>(p.frame));
    // The centroid of an anti-aliased disc under noise sigma 2 is within ~0.05 px; 0.1 px is
    // 0.35 mm on the floor.
    EXPECT_LT((p.point_in_floor_m - expected).norm(), 0.1 * kMetresPerPixel) << p.frame;
    EXPECT_FALSE(p.extrapolated);  // no hull given: nothing is outside it
  }
  EXPECT_FALSE(track.track.has_heading());  // one LED: no heading
}

TEST(CameraTrack, PointsOutsideTheReferenceHullAreFlaggedAndRepeatedTimesDropped) {
  std::mt19937 rng(6);
  // The reference pixels span only the left half of the image.
  const std::vector<Eigen::Vector2d> hull = {{20, 20}, {300, 20}, {300, 460}, {20, 460}};
  CameraTracker tracker(AffineModel(), hull, CameraTrackConfig{});
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector2d centre(202.0 + 5.0 * k, 240.0);  // past x = 300 from k = 20 on
    const double t_s = k == 30 ? 0.04 * 29 : 0.04 * k;     // frame 30 repeats frame 29's time
    tracker.Process(Frame{LedFrame(centre, rng), t_s, k});
  }
  const CameraTrack track = tracker.Finish();
  ASSERT_GE(track.points.size(), 38u);
  int outside = 0;
  for (const TrackPoint& p : track.points) {
    EXPECT_EQ(p.extrapolated, p.frame >= 20) << p.frame;
    outside += p.extrapolated ? 1 : 0;
  }
  EXPECT_EQ(track.extrapolated, outside);
  EXPECT_EQ(track.track.size(), track.points.size() - 1);  // the repeated time is not a second sample
}

}  // namespace
}  // namespace navcal::core
