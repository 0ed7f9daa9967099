// Detection and tracking on independent frames from tests/core/marker_frames (not the project's
// synthetic scenes): every visible LED found, no false marker, ids stable where the motion allows.
#include <cmath>
#include <iostream>
#include <map>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/detection/marker_detector.hpp"
#include "core/detection/marker_tracker.hpp"
#include "tests/core/marker_frames.hpp"

namespace navcal::core {
namespace {

using test::MarkerFrame;
using test::MarkerFrames;

// A row within this distance of the LED is that LED; anything else is a false marker. Far above
// the centroid error (hundredths of a pixel), far below the LED's own radius (3..6 px).
constexpr double kSameLedPx = 1.5;
// The target for weighted centres, RMS over all found LEDs. The frames' noise (sigma
// 1.5..3 grey levels) and the 4 x 4 sampled disc edge are what it absorbs.
constexpr double kCentroidRmsPx = 0.05;
// One sample's error bound in the tracking tests: a few times the RMS above.
constexpr double kSamplePx = 0.2;

struct Score {
  int led_frames = 0;
  int found = 0;
  int false_markers = 0;
  int rows_without_led = 0;
  double sum_sq = 0.0;
  double rms_px() const { return std::sqrt(sum_sq / std::max(1, found)); }
};

void Count(const MarkerFrame& frame, const TrackingResult& result, Score& score) {
  score.led_frames += frame.led_px.has_value();
  bool found = false;
  for (const auto& m : result.markers) {
    const double d = frame.led_px ? std::hypot(m.led.px - frame.led_px->x, m.led.py - frame.led_px->y) : 1e9;
    if (d <= kSameLedPx && !found) {
      found = true;
      score.sum_sq += d * d;
    } else {
      ++score.false_markers;
      score.rows_without_led += !frame.led_px.has_value();
    }
  }
  score.found += found;
}

std::vector<MarkerFrame> IndependentFrames(int count, std::uint64_t seed) {
  MarkerFrames frames({}, seed);
  std::vector<MarkerFrame> out;
  for (int i = 0; i < count; ++i) out.push_back(frames.Next());
  return out;
}

void Report(const char* what, const Score& s) {
  std::cout << what << ": found " << s.found << " of " << s.led_frames << ", false " << s.false_markers
            << " (in frames without LED " << s.rows_without_led << "), RMS " << s.rms_px() << " px\n";
}

TEST(MarkerFrames, ImageSequenceFindsEveryLedAndNoFalseMarker) {
  // `detect --images`: independent frames, each searched whole (the command's configuration).
  const auto frames = IndependentFrames(200, 11);
  MarkerTracker tracker({}, ForIndependentFrames({}));
  Score score;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    Count(frames[i], tracker.Process(frames[i].grey, static_cast<std::int64_t>(i), static_cast<double>(i) / 25.0),
          score);
  }
  Report("images", score);
  ASSERT_GT(score.led_frames, 150);  // the generator keeps about 85 % of frames with an LED
  EXPECT_EQ(score.found, score.led_frames);
  EXPECT_EQ(score.false_markers, 0);
  EXPECT_LE(score.rms_px(), kCentroidRmsPx);
}

TEST(MarkerFrames, TheSameFramesAsAVideoWithTheTrackerOn) {
  // Every frame a jump to anywhere: the windows miss, the same frame is searched whole, and the
  // marker is in that frame's rows.
  const auto frames = IndependentFrames(200, 11);
  MarkerTracker tracker;
  Score score;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    Count(frames[i], tracker.Process(frames[i].grey, static_cast<std::int64_t>(i), static_cast<double>(i) / 25.0),
          score);
  }
  Report("video, tracking", score);
  EXPECT_EQ(score.found, score.led_frames);
  EXPECT_EQ(score.false_markers, 0);
  EXPECT_LE(score.rms_px(), kCentroidRmsPx);
}

TEST(MarkerFrames, TrackerFollowsJumpsAndKeepsTheIdWhenTheJumpIsPlausible) {
  // Jumps of 50..300 px every 8th frame. At 25 Hz a track may have moved gate + max speed x dt =
  // 20 + 2000 x 0.04 = 100 px: shorter jumps keep the id, longer ones end it and start a new one
  // in the same frame. Jump lengths within 5 px of that bound are not drawn.
  MarkerFrames frames({}, 21);
  MarkerTracker tracker;
  cv::Point2d p(320.0, 240.0);
  int id = 0;
  int long_jumps = 0;
  for (int f = 0; f < 200; ++f) {
    bool long_jump = false;
    if (f > 0 && f % 8 == 0) {
      double d = 0.0;
      do d = frames.Uniform(50.0, 300.0);
      while (std::abs(d - 100.0) < 5.0);
      long_jump = d > 100.0;
      long_jumps += long_jump;
      // A direction that keeps the LED inside the frame.
      for (int attempt = 0; attempt < 1000; ++attempt) {
        const double a = frames.Uniform(0.0, 2.0 * M_PI);
        const cv::Point2d q(p.x + d * std::cos(a), p.y + d * std::sin(a));
        if (q.x > 20 && q.x < 620 && q.y > 20 && q.y < 460) {
          p = q;
          break;
        }
      }
    } else if (f > 0) {
      p.x += 2.0;
    }
    const auto frame = frames.At(p);
    const auto r = tracker.Process(frame.grey, f, f / 25.0);
    ASSERT_EQ(r.markers.size(), 1u) << "frame " << f;
    EXPECT_LT(std::hypot(r.markers[0].led.px - p.x, r.markers[0].led.py - p.y), kSamplePx) << "frame " << f;
    if (f == 0) id = r.markers[0].id;
    if (long_jump) {
      EXPECT_NE(r.markers[0].id, id) << "frame " << f;
      ASSERT_EQ(r.events.size(), 2u) << "frame " << f;
      EXPECT_EQ(r.events[0].kind, TrackEvent::Kind::kLoss);
      EXPECT_EQ(r.events[0].reason, TrackEvent::Reason::kJump);
      EXPECT_EQ(r.events[1].kind, TrackEvent::Kind::kLock);
      id = r.markers[0].id;
    } else {
      EXPECT_EQ(r.markers[0].id, id) << "frame " << f;
    }
  }
  EXPECT_GT(long_jumps, 5);
  EXPECT_EQ(id, 1 + long_jumps);
}

TEST(MarkerTracker, FrameTimesCarryTheTrackThroughDropsAndIrregularTiming) {
  // 600 px/s on a circle of 150 px (24 px per nominal frame, more than the 20 px gate), 10 % of
  // the frames dropped at random and every interval 0.6..1.4 of 40 ms: prediction from the frame
  // times keeps the one track, with no loss.
  MarkerFrames frames({}, 31);
  MarkerTracker tracker;
  double t = 0.0;
  int processed = 0;
  for (int f = 0; f < 300; ++f) {
    t += 0.04 * frames.Uniform(0.6, 1.4);
    if (frames.Uniform(0.0, 1.0) < 0.1) continue;  // dropped
    const double angle = 600.0 / 150.0 * t;
    const cv::Point2d p(320.0 + 150.0 * std::cos(angle), 240.0 + 150.0 * std::sin(angle));
    const auto r = tracker.Process(frames.At(p).grey, f, t);
    ++processed;
    ASSERT_EQ(r.markers.size(), 1u) << "frame " << f;
    EXPECT_EQ(r.markers[0].id, 1) << "frame " << f;
    EXPECT_EQ(r.reacquired, 0) << "frame " << f;  // found in its gate: the prediction held
    EXPECT_LT(std::hypot(r.markers[0].led.px - p.x, r.markers[0].led.py - p.y), kSamplePx) << "frame " << f;
    for (const auto& e : r.events) EXPECT_EQ(e.kind, TrackEvent::Kind::kLock) << "frame " << f;
  }
  EXPECT_GT(processed, 240);
}

TEST(MarkerTracker, OcclusionsOfOneToThirtyFrames) {
  // Hidden for 1..23 frames (unseen at most 24 x 40 ms < max_coast_s = 1 s): the same id when it
  // reappears. Hidden for 30: lost for occlusion after a second, a new id when it is back.
  MarkerFrames frames({}, 41);
  MarkerTracker tracker;
  const std::vector<int> hidden = {1, 2, 5, 10, 17, 23, 30};
  std::map<int, int> id_after;  // occlusion length -> id seen after it
  int f = 0;
  int occlusion_losses = 0;
  cv::Point2d p(40.0, 60.0);
  for (std::size_t k = 0; k <= hidden.size(); ++k) {
    for (int i = 0; i < 10; ++i, ++f) {  // visible
      p += cv::Point2d(0.8, 0.5);
      const auto r = tracker.Process(frames.At(p).grey, f, f / 25.0);
      ASSERT_EQ(r.markers.size(), 1u) << "frame " << f;
      EXPECT_LT(std::hypot(r.markers[0].led.px - p.x, r.markers[0].led.py - p.y), kSamplePx) << "frame " << f;
      if (i == 0 && k > 0) id_after[hidden[k - 1]] = r.markers[0].id;
    }
    if (k == hidden.size()) break;
    for (int i = 0; i < hidden[k]; ++i, ++f) {  // hidden, still moving
      p += cv::Point2d(0.8, 0.5);
      const auto r = tracker.Process(frames.At(std::nullopt).grey, f, f / 25.0);
      EXPECT_TRUE(r.markers.empty()) << "frame " << f;
      for (const auto& e : r.events) {
        EXPECT_EQ(e.reason, TrackEvent::Reason::kOcclusion);
        occlusion_losses += e.kind == TrackEvent::Kind::kLoss;
      }
    }
  }
  for (int h : hidden) EXPECT_EQ(id_after[h], h < 30 ? 1 : 2) << "after " << h << " hidden frames";
  EXPECT_EQ(occlusion_losses, 1);
}

TEST(MarkerTracker, TwoMarkersCrossingWithDroppedFramesKeepTheirIds) {
  // Two robots at 120 px/s on crossing lines, 16 px apart at the crossing (nearer, their discs'
  // skirts merge into one blob), 10 % of frames dropped.
  MarkerFrames frames({}, 51);
  MarkerTrackerConfig config;
  config.max_markers = 2;
  MarkerTracker tracker({}, config);
  std::map<int, int> robot_of_id;
  for (int f = 0; f < 100; ++f) {
    if (frames.Uniform(0.0, 1.0) < 0.1) continue;
    const double t = f / 25.0;
    const double s = 120.0 * (t - 2.0);
    const std::vector<cv::Point2d> truth = {{320.0 + s, 240.0 - 8.0 + 0.05 * s}, {320.0 - s, 240.0 + 8.0 + 0.05 * s}};
    const auto r = tracker.Process(frames.With(truth).grey, f, t);
    ASSERT_EQ(r.markers.size(), 2u) << "frame " << f;
    for (const auto& m : r.markers) {
      const int robot = std::hypot(m.led.px - truth[0].x, m.led.py - truth[0].y) <
                                std::hypot(m.led.px - truth[1].x, m.led.py - truth[1].y)
                            ? 0
                            : 1;
      // Near the crossing the other disc's skirt leans on the centre: 0.3 px.
      EXPECT_LT(std::hypot(m.led.px - truth[robot].x, m.led.py - truth[robot].y), 0.3) << "frame " << f;
      const auto [it, inserted] = robot_of_id.emplace(m.id, robot);
      EXPECT_EQ(it->second, robot) << "id " << m.id << " jumped to robot " << robot << " at frame " << f;
    }
  }
  EXPECT_EQ(robot_of_id.size(), 2u);
}

TEST(MarkerDetector, ADimWidePatchNeverOutranksASmallBrightLed) {
  // max_markers = 1 keeps the most LED-like candidate, not the largest: a patch as bright as 60 %
  // of the LED and ten times its area against a radius-3 saturated disc, at a fixed level low
  // enough for both to be blobs, and in auto mode.
  test::MarkerFramesConfig none;
  none.glare_max = 0;
  none.speck_max = 0;
  none.led_radius_max_px = 3.0;
  MarkerFrames frames(none, 61);
  auto frame = frames.At(cv::Point2d(400.3, 200.6));
  cv::Mat patch(frame.grey.size(), CV_8UC1, cv::Scalar(0));
  for (int y = 0; y < patch.rows; ++y) {
    for (int x = 0; x < patch.cols; ++x) {
      const double r2 = ((x - 200.0) * (x - 200.0) + (y - 240.0) * (y - 240.0)) / (2.0 * 9.0 * 9.0);
      patch.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(130.0 * std::exp(-r2)));
    }
  }
  cv::add(frame.grey, patch, frame.grey);  // saturating
  for (bool automatic : {false, true}) {
    MarkerDetectorConfig config;
    config.auto_threshold = automatic;
    config.threshold = 90;
    config.max_markers = 1;
    const auto result = MarkerDetector(config).Detect(frame.grey);
    ASSERT_EQ(result.markers.size(), 1u) << "auto " << automatic;
    EXPECT_NEAR(result.markers[0].px, 400.3, kSamplePx) << "auto " << automatic;
    EXPECT_NEAR(result.markers[0].py, 200.6, kSamplePx) << "auto " << automatic;
  }
}

TEST(MarkerDetector, ShapeScoreSeparatesLedDiscsFromGlarePatches) {
  // The shape terms on their own (auto mode with both rejections off): LED discs of radius 3..6 px
  // score high, Gaussian patches of sigma 8 px and wider low, at any brightness. The bounds leave
  // room for the noise and the discs' random blur (0.5..1 px); docs/detection.md quotes the output.
  MarkerDetectorConfig config;
  config.auto_min_shape = 0.0;
  config.auto_min_relative_score = 0.0;
  MarkerDetector detector(config);
  test::MarkerFramesConfig plain;
  plain.glare_max = 0;
  plain.speck_max = 0;
  for (double radius : {3.0, 4.5, 6.0}) {
    plain.led_radius_min_px = plain.led_radius_max_px = radius;
    MarkerFrames frames(plain, 81);
    const auto result = detector.Detect(frames.At(cv::Point2d(320.4, 240.7)).grey);
    ASSERT_EQ(result.markers.size(), 1u) << "radius " << radius;
    const auto& m = result.markers[0];
    std::cout << "disc r " << radius << ": shape " << m.shape << " score " << m.score << "\n";
    EXPECT_GE(m.shape, 0.9) << "radius " << radius;
  }
  for (double sigma : {8.0, 12.0, 25.0}) {
    for (double amplitude : {60.0, 150.0}) {
      cv::Mat frame(480, 640, CV_8UC1);
      for (int y = 0; y < frame.rows; ++y) {
        for (int x = 0; x < frame.cols; ++x) {
          const double r2 = ((x - 320.0) * (x - 320.0) + (y - 240.0) * (y - 240.0)) / (2.0 * sigma * sigma);
          frame.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(std::lround(30.0 + amplitude * std::exp(-r2)));
        }
      }
      const auto result = detector.Detect(frame);
      ASSERT_EQ(result.markers.size(), 1u) << "sigma " << sigma << " amplitude " << amplitude;
      const auto& m = result.markers[0];
      std::cout << "glare sigma " << sigma << " amplitude " << amplitude << ": shape " << m.shape << " score "
                << m.score << "\n";
      EXPECT_LT(m.shape, MarkerDetectorConfig{}.auto_min_shape) << "sigma " << sigma << " amplitude " << amplitude;
    }
  }
}

TEST(MarkerDetector, TheScanIsTheOneThisBuildAskedFor) {
#if defined(NAVCAL_SCALAR_SCAN) || !defined(__SSE2__)
  EXPECT_FALSE(SimdScan());
#else
  EXPECT_TRUE(SimdScan());
#endif
}

}  // namespace
}  // namespace navcal::core
