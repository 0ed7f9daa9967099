// core::CameraTracker: frames with one LED in, the floor track out. The frames come from this
// file's own drawing (a saturated disc with a soft edge on a dim noisy floor), the calibration is a
// known affine map, so every expected floor point is computed by hand.
#include "core/evaluation/camera_track.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <utility>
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

// A floor model that stretches x and y differently and shears: an image direction is not the floor's.
Eigen::Vector2d StretchedFloor(const Eigen::Vector2d& px) {
  return Eigen::Vector2d(0.0035 * px.x() + 0.0009 * px.y(), 0.0026 * px.y()) + Eigen::Vector2d(0.1, 0.2);
}

FloorModel StretchedModel() {
  std::vector<ReferencePoint> points;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 4; ++j) {
      const Eigen::Vector2d px(40 + 110.0 * i, 40 + 130.0 * j);
      points.push_back({std::to_string(points.size() + 1), px, StretchedFloor(px)});
    }
  return FitPolynomialOrder(points, 1).model;
}

// Discs (centre, radius px) on the noisy floor of LedFrame.
cv::Mat LedsFrame(const std::vector<std::pair<Eigen::Vector2d, int>>& leds, std::mt19937& rng) {
  cv::Mat image(480, 640, CV_8UC1);
  std::normal_distribution<double> noise(40.0, 2.0);
  for (int y = 0; y < image.rows; ++y)
    for (int x = 0; x < image.cols; ++x) image.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(noise(rng));
  for (const auto& [centre, radius] : leds) {
    const cv::Point c(static_cast<int>(std::lround(centre.x() * 16)), static_cast<int>(std::lround(centre.y() * 16)));
    cv::circle(image, c, radius * 16, cv::Scalar(255), cv::FILLED, cv::LINE_AA, 4);
  }
  return image;
}

CameraTrackConfig TwoLedConfig(int markers) {
  CameraTrackConfig config;
  config.tracker.max_markers = markers;
  config.tracker.pair.enabled = true;  // the larger LED is the main one
  return config;
}

// A two-LED marker turning on the spot: main LED (radius 5) fixed, the other (radius 3) 24 px away
// at image angle a_k.
std::pair<Eigen::Vector2d, Eigen::Vector2d> TurningPair(int k) {
  const Eigen::Vector2d main(320.0, 240.0);
  const double a = 0.05 * k;
  return {main, main + 24.0 * Eigen::Vector2d(std::cos(a), std::sin(a))};
}

TEST(CameraTrack, TwoLedHeadingsAreMeasuredOnTheFloorNotInTheImage) {
  std::mt19937 rng(11);
  constexpr double kOffset = 0.3;  // the second LED 0.3 rad to the left of straight ahead
  CameraTrackConfig config = TwoLedConfig(1);
  config.pair_heading_offset_rad = kOffset;
  CameraTracker tracker(StretchedModel(), {}, config);
  for (int k = 0; k < 60; ++k) {
    const auto [main, other] = TurningPair(k);
    tracker.Process(Frame{LedsFrame({{main, 5}, {other, 3}}, rng), 0.04 * k, k});
  }
  const CameraTrack track = tracker.Finish();
  ASSERT_EQ(track.points.size(), 60u);
  ASSERT_TRUE(track.track.has_heading());
  double worst = 0.0, worst_image = 0.0;
  for (std::size_t i = 0; i < track.points.size(); ++i) {
    const TrackPoint& p = track.points[i];
    const auto [main, other] = TurningPair(static_cast<int>(p.frame));
    const Eigen::Vector2d d = StretchedFloor(other) - StretchedFloor(main);
    const double expected = WrapAngle(std::atan2(d.y(), d.x()) - kOffset);
    ASSERT_TRUE(p.heading_rad.has_value()) << i;
    ASSERT_TRUE(p.other_in_floor_m.has_value()) << i;
    EXPECT_LT((*p.other_in_floor_m - StretchedFloor(other)).norm(), 0.1 * 0.0035) << i;
    worst = std::max(worst, std::abs(WrapAngle(*p.heading_rad - expected)));
    worst_image = std::max(worst_image, std::abs(WrapAngle(0.05 * static_cast<double>(p.frame) - kOffset - expected)));
    EXPECT_EQ(track.track.poses()[i].theta_rad, *p.heading_rad) << i;
  }
  // Centroids within ~0.05 px, 24 px apart: ~0.002 rad; the image angle is off by up to 0.3 rad
  // on this floor.
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(worst_image, 0.1);
  std::printf("  floor heading error %.4f rad; the image angle would be off by up to %.3f rad\n", worst, worst_image);
}

TEST(CameraTrack, FramesWhereThePairWasNotSeenTakeTheHeadingBetweenTheirNeighbours) {
  std::mt19937 rng(12);
  CameraTracker tracker(StretchedModel(), {}, TwoLedConfig(1));
  for (int k = 0; k < 30; ++k) {
    const auto [main, other] = TurningPair(k);
    const bool single = k >= 10 && k < 14;  // the second LED hidden for four frames
    std::vector<std::pair<Eigen::Vector2d, int>> leds = {{main, 5}};
    if (!single) leds.emplace_back(other, 3);
    tracker.Process(Frame{LedsFrame(leds, rng), 0.04 * k, k});
  }
  const CameraTrack track = tracker.Finish();
  ASSERT_EQ(track.points.size(), 30u);
  ASSERT_TRUE(track.track.has_heading());
  const auto& poses = track.track.poses();
  for (int k = 10; k < 14; ++k) {
    EXPECT_FALSE(track.points[k].heading_rad.has_value()) << k;
    const double u = (k - 9) / 5.0;
    const double expected = WrapAngle(*track.points[9].heading_rad +
                                      u * WrapAngle(*track.points[14].heading_rad - *track.points[9].heading_rad));
    EXPECT_NEAR(poses[static_cast<std::size_t>(k)].theta_rad, expected, 1e-12) << k;
  }
}

// Two robots with two-LED markers, one of them hidden for a while (a loss, then a new id): every id
// becomes a tracklet, and the recording's detections replay them to the last bit.
TEST(CameraTrack, EveryTrackIsKeptAndTwoLedTrackletsReplayToTheLastBit) {
  std::mt19937 rng(13);
  const FloorModel model = StretchedModel();
  const CameraTrackConfig config = TwoLedConfig(2);
  CameraTracker tracker(model, {}, config);
  const std::string dir = (std::filesystem::temp_directory_path() / "navcal_camera_track_tracklets").string();
  std::filesystem::remove_all(dir);
  RecordingMeta meta;
  meta.video = false;
  meta.detections = true;
  {
    RecordingWriter writer(dir, meta);
    for (int k = 0; k < 100; ++k) {
      const double t_s = k / 29.97 + 0.1;
      const Eigen::Vector2d a(120.0 + 2.1 * k, 150.0), b(500.0 - 1.7 * k, 360.0 - 0.5 * k);
      const double ha = 0.03 * k, hb = -0.02 * k;
      std::vector<std::pair<Eigen::Vector2d, int>> leds = {{a, 5},
                                                           {a + 22.0 * Eigen::Vector2d(std::cos(ha), std::sin(ha)), 3}};
      if (k < 40 || k >= 75) {  // b hidden 35 frames (1.2 s): lost, then a new id
        leds.emplace_back(b, 5);
        leds.emplace_back(b + 22.0 * Eigen::Vector2d(std::cos(hb), std::sin(hb)), 3);
      }
      const Frame frame{LedsFrame(leds, rng), t_s, k};
      tracker.Process(frame);
      writer.AddTracking(writer.AddFrame(cv::Mat(), t_s, 0.01), t_s, tracker.last());
    }
  }
  const CameraTrack live = tracker.Finish();
  const CameraTrack replayed = ReplayCameraTrack(RecordingReader(dir).ReadTracking(), model, {});
  std::filesystem::remove_all(dir);
  ASSERT_EQ(live.tracklets.size(), 3u);  // a, b, b again
  EXPECT_EQ(live.tracklets[0].track_id, 1);
  EXPECT_EQ(live.tracklets[2].track_id, 3);
  EXPECT_EQ(live.tracklets[0].points.size(), 100u);
  EXPECT_EQ(live.tracklets[1].points.size(), 40u);
  EXPECT_EQ(live.tracklets[2].points.size(), 25u);
  EXPECT_EQ(live.points.size(), live.tracklets[0].points.size());  // `points` stay the first one's
  for (const auto& t : live.tracklets) EXPECT_TRUE(t.track.has_heading()) << t.track_id;
  ASSERT_EQ(replayed.tracklets.size(), live.tracklets.size());
  for (std::size_t j = 0; j < live.tracklets.size(); ++j) {
    const Tracklet &a = replayed.tracklets[j], &b = live.tracklets[j];
    EXPECT_EQ(a.track_id, b.track_id);
    ASSERT_EQ(a.points.size(), b.points.size());
    for (std::size_t i = 0; i < b.points.size(); ++i) {
      EXPECT_EQ(a.points[i].point_in_floor_m, b.points[i].point_in_floor_m) << j << " " << i;
      EXPECT_EQ(a.points[i].other_in_floor_m, b.points[i].other_in_floor_m) << j << " " << i;
      EXPECT_EQ(a.points[i].heading_rad, b.points[i].heading_rad) << j << " " << i;
    }
    ASSERT_EQ(a.track.size(), b.track.size());
    for (std::size_t i = 0; i < b.track.size(); ++i) {
      EXPECT_EQ(a.track.poses()[i].t_s, b.track.poses()[i].t_s);
      EXPECT_EQ(a.track.poses()[i].theta_rad, b.track.poses()[i].theta_rad);
    }
  }
}

}  // namespace
}  // namespace navcal::core
