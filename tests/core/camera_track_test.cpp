// core::CameraTracker: frames with one LED in, the floor track out. The frames come from this
// file's own drawing (a saturated disc with a soft edge on a dim noisy floor), the calibration is a
// known affine map, so every expected floor point is computed by hand.
#include "core/evaluation/camera_track.hpp"

#include <cmath>
#include <filesystem>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/calibration/floor_calibration.hpp"
#include "core/io/recording.hpp"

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

TEST(CameraTrack, TheRecordedTrackerOutputReplaysToTheSameTrackToTheLastBit) {
  // What `navcal run` measures as the frames are made, against what `navcal evaluate` makes of the
  // recording's detections.csv without the video: the same points, floor positions, events and
  // counts, compared with ==. The LED leaves the hull (extrapolated points from frame 33 on),
  // vanishes for 1.3 s (an occlusion: a loss, then a lock of a new track, which is not the
  // robot's) and its times are not decimal.
  std::mt19937 rng(8);
  const std::vector<Eigen::Vector2d> hull = {{20, 20}, {250, 20}, {250, 460}, {20, 460}};
  CameraTracker tracker(AffineModel(), hull, CameraTrackConfig{});
  const std::string dir = (std::filesystem::temp_directory_path() / "navcal_camera_track_replay").string();
  std::filesystem::remove_all(dir);
  RecordingMeta meta;
  meta.video = false;
  meta.detections = true;
  {
    RecordingWriter writer(dir, meta);
    const cv::Mat dark(480, 640, CV_8UC1, cv::Scalar(40));
    for (int k = 0; k < 120; ++k) {
      const double t_s = k / 29.97 + 1.0 / 3.0;
      const Eigen::Vector2d centre(150.0 + 3.1 * k, 200.0 + 0.9 * k);
      const bool hidden = k >= 50 && k < 90;
      const Frame frame{hidden ? dark : LedFrame(centre, rng), t_s, k};
      tracker.Process(frame);
      const std::int64_t index = writer.AddFrame(cv::Mat(), t_s, 0.01);
      writer.AddTracking(index, t_s, tracker.last());
    }
  }
  const CameraTrack live = tracker.Finish();
  const CameraTrack replayed = ReplayCameraTrack(RecordingReader(dir).ReadTracking(), AffineModel(), hull);
  std::filesystem::remove_all(dir);
  // The scene must exercise what it is for, or the comparison proves little.
  ASSERT_GT(live.extrapolated, 10);
  ASSERT_GE(live.events.size(), 3u);  // lock, loss, lock
  ASSERT_GT(live.points.size(), 40u);
  EXPECT_EQ(replayed.frames, live.frames);
  EXPECT_EQ(replayed.extrapolated, live.extrapolated);
  ASSERT_EQ(replayed.events.size(), live.events.size());
  for (std::size_t i = 0; i < live.events.size(); ++i) {
    EXPECT_EQ(replayed.events[i].kind, live.events[i].kind) << i;
    EXPECT_EQ(replayed.events[i].frame, live.events[i].frame) << i;
  }
  ASSERT_EQ(replayed.points.size(), live.points.size());
  for (std::size_t i = 0; i < live.points.size(); ++i) {
    const TrackPoint &a = replayed.points[i], &b = live.points[i];
    EXPECT_EQ(a.frame, b.frame) << i;
    EXPECT_EQ(a.t_s, b.t_s) << i;
    EXPECT_EQ(a.marker.px, b.marker.px) << i;
    EXPECT_EQ(a.marker.py, b.marker.py) << i;
    EXPECT_EQ(a.point_in_floor_m, b.point_in_floor_m) << i;
    EXPECT_EQ(a.extrapolated, b.extrapolated) << i;
  }
  ASSERT_EQ(replayed.track.size(), live.track.size());
  for (std::size_t i = 0; i < live.track.size(); ++i) {
    EXPECT_EQ(replayed.track.poses()[i].t_s, live.track.poses()[i].t_s) << i;
    EXPECT_EQ(replayed.track.poses()[i].x_m, live.track.poses()[i].x_m) << i;
    EXPECT_EQ(replayed.track.poses()[i].y_m, live.track.poses()[i].y_m) << i;
  }
}

}  // namespace
}  // namespace navcal::core
