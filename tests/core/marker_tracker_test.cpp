#include "core/detection/marker_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "tools/synthetic/synthetic_led.hpp"

namespace navcal::core {
namespace {

using testing::LedProfile;
using testing::RenderScene;
using testing::SyntheticLed;
using testing::SyntheticScene;

SyntheticScene Floor(std::uint64_t seed) {
  SyntheticScene scene;
  scene.width = 320;
  scene.height = 240;
  scene.noise_sigma = 2.0;
  // No specks here: a speck touching an LED moves its centre by a fair part of a pixel, which is
  // the detector's business (marker_detector_test); these tests are about track logic.
  scene.specks = 0;
  scene.seed = seed;
  return scene;
}

// Position error allowed on a tracked LED: sub-pixel centroid plus noise (detector tests: 0.05 px
// RMS); 0.2 px is a bound on single samples, not the RMS.
constexpr double kPositionTolPx = 0.2;

TEST(MarkerTracker, LocksThenTracksInAWindow) {
  MarkerTracker tracker;
  for (int f = 0; f < 10; ++f) {
    auto scene = Floor(f);
    scene.leds.push_back({60.0 + 3.3 * f, 100.0 + 1.7 * f, 4.0, 250.0, LedProfile::kGaussian});
    const auto r = tracker.Process(RenderScene(scene), f, f / 25.0);
    ASSERT_EQ(r.markers.size(), 1u) << "frame " << f;
    EXPECT_EQ(r.markers[0].id, 1);
    EXPECT_NEAR(r.markers[0].led.px, 60.0 + 3.3 * f, kPositionTolPx);
    EXPECT_EQ(r.full_frame_search, f == 0) << "frame " << f;
    EXPECT_EQ(r.events.size(), f == 0 ? 1u : 0u);
  }
}

// A steady track's window shrinks to three times its recent misses (at least min_search_radius_px,
// 4 px): a robot moving 8 px a frame that stops dead lies 8 px from its prediction, outside the
// window, and that frame is searched whole, the marker found all the same. Moving 3 px a frame, the
// stop stays within the 4 px and the window holds it.
TEST(MarkerTracker, ATightWindowThatMissesSearchesTheWholeFrameAndKeepsTheTrack) {
  for (const double step : {8.0, 3.0}) {
    MarkerTracker tracker;
    constexpr int kStop = 20;  // the robot moves until this frame, then stands
    for (int f = 0; f < kStop + 4; ++f) {
      auto scene = Floor(f);
      const double x = 40.0 + step * std::min(f, kStop);
      scene.leds.push_back({x, 120.0, 4.0, 250.0, LedProfile::kGaussian});
      const auto r = tracker.Process(RenderScene(scene), f, f / 25.0);
      ASSERT_EQ(r.markers.size(), 1u) << "step " << step << ", frame " << f;
      EXPECT_EQ(r.markers[0].id, 1);
      EXPECT_NEAR(r.markers[0].led.px, x, kPositionTolPx) << "step " << step << ", frame " << f;
      // Frame kStop + 1 is predicted at the stop's own 8 px further on; its window, three times that
      // miss wide, holds the marker again.
      const bool whole = f == 0 || (step == 8.0 && f == kStop + 1);
      EXPECT_EQ(r.full_frame_search, whole) << "step " << step << ", frame " << f;
    }
  }
}

TEST(MarkerTracker, SurvivesATenFrameOcclusion) {
  MarkerTrackerConfig config;
  config.max_coast_s = 0.6;  // 15 frames at 25 Hz
  MarkerTracker tracker({}, config);
  int losses = 0;
  for (int f = 0; f < 40; ++f) {
    auto scene = Floor(100 + f);
    const double x = 40.0 + 5.0 * f;  // 5 px per frame: the occluded stretch is 50 px
    const double y = 120.0 + 0.8 * f;
    const bool occluded = f >= 15 && f < 25;
    if (!occluded) scene.leds.push_back({x, y, 4.0, 250.0, LedProfile::kGaussian});
    const auto r = tracker.Process(RenderScene(scene), f, f / 25.0);
    for (const auto& e : r.events) losses += e.kind == TrackEvent::Kind::kLoss;
    if (occluded) {
      EXPECT_TRUE(r.markers.empty()) << "frame " << f;
      EXPECT_TRUE(r.full_frame_search) << "frame " << f;  // fall back to full frame while missing
      continue;
    }
    ASSERT_EQ(r.markers.size(), 1u) << "frame " << f;
    EXPECT_EQ(r.markers[0].id, 1) << "frame " << f;  // the same track after the occlusion
    EXPECT_NEAR(r.markers[0].led.px, x, kPositionTolPx);
    EXPECT_NEAR(r.markers[0].led.py, y, kPositionTolPx);
  }
  EXPECT_EQ(losses, 0);
  EXPECT_EQ(tracker.tracks(), 1);
}

TEST(MarkerTracker, ReportsLossAndRelocksWithANewId) {
  MarkerTrackerConfig config;
  config.max_coast_s = 0.22;  // 5 frames at 25 Hz and a margin for rounding; lost at the 6th miss
  MarkerTracker tracker({}, config);
  std::vector<TrackEvent> events;
  for (int f = 0; f < 20; ++f) {
    auto scene = Floor(200 + f);
    if (f < 5 || f >= 12) scene.leds.push_back({100.0, 100.0, 4.0, 250.0, LedProfile::kGaussian});
    const auto r = tracker.Process(RenderScene(scene), f, f * 0.04);
    events.insert(events.end(), r.events.begin(), r.events.end());
  }
  ASSERT_EQ(events.size(), 3u);
  EXPECT_EQ(events[0].kind, TrackEvent::Kind::kLock);
  EXPECT_EQ(events[0].frame, 0);
  EXPECT_EQ(events[1].kind, TrackEvent::Kind::kLoss);
  EXPECT_EQ(events[1].reason, TrackEvent::Reason::kOcclusion);
  EXPECT_EQ(events[1].id, 1);
  EXPECT_EQ(events[1].frame, 10);  // last seen at 4, missed 5..9 coasting, lost at the 6th miss
  EXPECT_EQ(events[2].kind, TrackEvent::Kind::kLock);
  EXPECT_EQ(events[2].reason, TrackEvent::Reason::kNewMarker);
  EXPECT_EQ(events[2].id, 2);
  EXPECT_EQ(events[2].frame, 12);
}

TEST(MarkerTracker, IdsStayStableWhenMarkersPassNearEachOther) {
  // Three robots; A and B cross paths, passing 12 px apart (three LED radii) at frame 20.
  MarkerTrackerConfig config;
  config.max_markers = 3;
  MarkerTracker tracker({}, config);
  auto truth = [](int robot, int f) -> cv::Point2d {
    const double s = f - 20.0;
    if (robot == 0) return {160.0 + 4.0 * s, 100.0 + 6.0 + 0.1 * s};
    if (robot == 1) return {160.0 - 4.0 * s, 100.0 - 6.0 - 0.1 * s};
    return {60.0 + 1.0 * f, 200.0};
  };
  std::map<int, int> robot_of_id;
  for (int f = 0; f < 40; ++f) {
    auto scene = Floor(300 + f);
    for (int robot = 0; robot < 3; ++robot) {
      const auto p = truth(robot, f);
      scene.leds.push_back({p.x, p.y, 4.0, 250.0, LedProfile::kGaussian});
    }
    const auto r = tracker.Process(RenderScene(scene), f, f / 25.0);
    ASSERT_EQ(r.markers.size(), 3u) << "frame " << f;
    for (const auto& m : r.markers) {
      int nearest = 0;
      double best = 1e9;
      for (int robot = 0; robot < 3; ++robot) {
        const auto p = truth(robot, f);
        const double d = std::hypot(m.led.px - p.x, m.led.py - p.y);
        if (d < best) best = d, nearest = robot;
      }
      // Near the crossing the other LED's skirt leans on the centroid a little: 0.3 px.
      EXPECT_LT(best, 0.3) << "frame " << f << " id " << m.id;
      auto [it, inserted] = robot_of_id.emplace(m.id, nearest);
      EXPECT_EQ(it->second, nearest) << "id " << m.id << " jumped to robot " << nearest << " at frame " << f;
    }
  }
  EXPECT_EQ(robot_of_id.size(), 3u);
}

TEST(MarkerTracker, TwoLedMarkerGivesHeadingWithinHalfADegree) {
  MarkerTrackerConfig config;
  config.pair.enabled = true;
  config.pair.key = LedPairKey::kSize;
  MarkerTracker tracker({}, config);
  int f = 0;
  for (double heading_deg = -180.0; heading_deg < 180.0; heading_deg += 17.0, ++f) {
    const double h = heading_deg * M_PI / 180.0;
    auto scene = Floor(400 + f);
    const double x = 160.3, y = 120.6, d = 28.0;  // main LED at the axle, front LED 28 px ahead
    scene.leds.push_back({x, y, 5.5, 250.0, LedProfile::kGaussian});
    scene.leds.push_back({x + d * std::cos(h), y + d * std::sin(h), 3.5, 250.0, LedProfile::kGaussian});
    const auto r = tracker.Process(RenderScene(scene), f, f / 25.0);
    ASSERT_EQ(r.markers.size(), 1u) << heading_deg;
    ASSERT_TRUE(r.markers[0].heading_rad.has_value());
    EXPECT_NEAR(r.markers[0].led.px, x, kPositionTolPx);
    EXPECT_NEAR(r.markers[0].led.py, y, kPositionTolPx);
    const double err = std::remainder(*r.markers[0].heading_rad - h, 2.0 * M_PI) * 180.0 / M_PI;
    EXPECT_LT(std::abs(err), 0.5) << "heading " << heading_deg;  // the bound
  }
}

TEST(MarkerTracker, PairByBrightness) {
  Marker bright, dim;
  bright.px = 10;
  bright.py = 10;
  bright.area_px = 20;
  bright.flux = 5000;
  dim.px = 10;
  dim.py = 30;
  dim.area_px = 40;
  dim.flux = 1000;
  LedPairConfig config;
  config.key = LedPairKey::kBrightness;
  const auto units = PairLeds({dim, bright}, config);
  ASSERT_EQ(units.size(), 1u);
  EXPECT_DOUBLE_EQ(units[0].led.px, 10.0);
  EXPECT_DOUBLE_EQ(units[0].led.py, 10.0);
  EXPECT_NEAR(*units[0].heading_rad, M_PI / 2, 1e-12);  // +y: down the image
}

TEST(MarkerTracker, RejectsBadConfig) {
  MarkerTrackerConfig config;
  config.max_markers = 0;
  EXPECT_THROW(MarkerTracker({}, config), InputError);
  config = MarkerTrackerConfig{};
  config.min_search_radius_px = 0;
  try {
    MarkerTracker tracker({}, config);
    FAIL() << "accepted min_search_radius_px 0";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("min_search_radius_px"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navcal::core
