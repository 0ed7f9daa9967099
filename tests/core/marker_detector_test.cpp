#include "core/detection/marker_detector.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "core/base/error.hpp"
#include "core/detection/glare_mask.hpp"
#include "tools/synthetic/bench_frames.hpp"
#include "tools/synthetic/synthetic_led.hpp"

namespace navcal::core {
namespace {

using testing::LedProfile;
using testing::RenderScene;
using testing::SyntheticLed;
using testing::SyntheticRandom;
using testing::SyntheticScene;

struct AccuracyStats {
  double rms_px = 0.0;
  int missed = 0;
  int extra = 0;
};

// RMS centre error over many LEDs at random sub-pixel centres, radii 3..6 px, with sensor noise.
AccuracyStats MeasureAccuracy(CentroidMode mode, LedProfile profile, double amplitude, double noise_sigma,
                              std::uint64_t seed) {
  MarkerDetectorConfig config;
  config.centroid = mode;
  MarkerDetector detector(config);
  SyntheticRandom rng(seed);
  AccuracyStats stats;
  double sum_sq = 0.0;
  int n = 0;
  for (int i = 0; i < 200; ++i) {
    SyntheticScene scene;
    scene.width = 64;
    scene.height = 64;
    scene.noise_sigma = noise_sigma;
    scene.seed = seed * 1000 + i;
    SyntheticLed led;
    led.x_px = rng.Uniform(24, 40);
    led.y_px = rng.Uniform(24, 40);
    led.radius_px = 3.0 + 3.0 * (i % 4) / 3.0;  // 3, 4, 5, 6
    led.amplitude = amplitude;
    led.profile = profile;
    scene.leds.push_back(led);
    const auto result = detector.Detect(RenderScene(scene));
    if (result.markers.empty()) {
      ++stats.missed;
      continue;
    }
    stats.extra += static_cast<int>(result.markers.size()) - 1;
    const auto& m = result.markers.front();
    sum_sq += (m.px - led.x_px) * (m.px - led.x_px) + (m.py - led.y_px) * (m.py - led.y_px);
    ++n;
  }
  stats.rms_px = std::sqrt(sum_sq / std::max(1, n));
  return stats;
}

// The target: 0.05 px RMS in weighted mode on LEDs of radius 3..6 px with sensor noise
// (sigma 2 grey levels, a typical webcam at low gain).
constexpr double kWeightedRmsPx = 0.05;

TEST(MarkerDetector, WeightedCentroidIsSubPixelOnGaussianLeds) {
  const auto stats = MeasureAccuracy(CentroidMode::kWeighted, LedProfile::kGaussian, 200.0, 2.0, 1);
  EXPECT_EQ(stats.missed, 0);
  EXPECT_EQ(stats.extra, 0);
  EXPECT_LE(stats.rms_px, kWeightedRmsPx);
}

TEST(MarkerDetector, WeightedCentroidIsSubPixelOnSaturatedDiscs) {
  const auto stats = MeasureAccuracy(CentroidMode::kWeighted, LedProfile::kDisc, 300.0, 2.0, 2);
  EXPECT_EQ(stats.missed, 0);
  EXPECT_EQ(stats.extra, 0);
  EXPECT_LE(stats.rms_px, kWeightedRmsPx);
}

TEST(MarkerDetector, WeightedIsMoreAccurateThanBinary) {
  const auto weighted = MeasureAccuracy(CentroidMode::kWeighted, LedProfile::kGaussian, 200.0, 2.0, 3);
  const auto binary = MeasureAccuracy(CentroidMode::kBinary, LedProfile::kGaussian, 200.0, 2.0, 3);
  std::cout << "rms weighted " << weighted.rms_px << " px, binary " << binary.rms_px << " px\n";
  EXPECT_EQ(binary.missed, 0);
  // Binary: the mean of thresholded pixels jumps with the pixel grid; its error is a fair part of
  // a pixel (about 0.1..0.2 px RMS) but still bounded well under a pixel.
  EXPECT_LE(binary.rms_px, 0.3);
  // Weighted must beat it clearly (at least twice as accurate), which is why it is the default.
  EXPECT_LT(2.0 * weighted.rms_px, binary.rms_px);
}

SyntheticScene FloorWithGlareAndSpecks() {
  SyntheticScene scene;
  scene.background = 25.0;
  scene.noise_sigma = 2.5;
  scene.specks = 60;       // 1x1 and 2x2 specks at full brightness
  scene.speck_max_px = 4;  // up to 4x4: still below the 5 px rule
  scene.glares.push_back({150.0, 120.0, 14.0, 6.0, 35.0});
  scene.glares.push_back({420.0, 300.0, 9.0, 9.0, 45.0});
  scene.glares.push_back({520.0, 80.0, 30.0, 20.0, 30.0});
  scene.seed = 7;
  return scene;
}

TEST(MarkerDetector, RejectsDimGlareAndSpecksInAutoAndFixedMode) {
  auto scene = FloorWithGlareAndSpecks();
  scene.leds.push_back({300.3, 200.7, 4.0, 300.0, LedProfile::kGaussian});
  const cv::Mat frame = RenderScene(scene);
  for (bool automatic : {true, false}) {
    MarkerDetectorConfig config;
    config.auto_threshold = automatic;
    MarkerDetector detector(config);
    const auto result = detector.Detect(frame);
    ASSERT_EQ(result.markers.size(), 1u) << "auto " << automatic;
    // A speck merged into the LED could move it; 0.15 px allows for noise only.
    EXPECT_NEAR(result.markers[0].px, 300.3, 0.15);
    EXPECT_NEAR(result.markers[0].py, 200.7, 0.15);
    EXPECT_GT(result.rejected, 0);  // the specks were seen and rejected, not missed
  }
}

TEST(MarkerDetector, NoMarkerOnAFloorWithOnlyGlareAndSpecks) {
  const cv::Mat frame = RenderScene(FloorWithGlareAndSpecks());
  MarkerDetectorConfig fixed;
  fixed.auto_threshold = false;
  EXPECT_TRUE(MarkerDetector(fixed).Detect(frame).markers.empty());
  // In auto mode the brightest glare sets the level; with min_peak the dim glare is still no marker.
  MarkerDetectorConfig automatic;
  automatic.min_peak = 128;
  EXPECT_TRUE(MarkerDetector(automatic).Detect(frame).markers.empty());
}

TEST(MarkerDetector, SizeRuleIsThePapers5PxOnBothAxes) {
  // Saturated square blocks: exact pixel extents, no anti-aliasing.
  for (int w = 3; w <= 7; ++w) {
    for (int h = 3; h <= 7; ++h) {
      cv::Mat frame(60, 60, CV_8UC1, cv::Scalar(20));
      frame(cv::Rect(20, 20, w, h)).setTo(250);
      MarkerDetectorConfig config;
      config.max_aspect_ratio = 3.0;
      const auto result = MarkerDetector(config).Detect(frame);
      const bool expected = w >= 5 && h >= 5;
      ASSERT_EQ(result.markers.size(), expected ? 1u : 0u) << w << "x" << h;
      if (expected) {
        EXPECT_EQ(result.markers[0].width_px, w);
        EXPECT_EQ(result.markers[0].height_px, h);
        EXPECT_EQ(result.markers[0].area_px, w * h);
        EXPECT_EQ(result.markers[0].peak, 250);
        // Exact for a flat block: the centre of pixels x..x+w-1 is x + (w-1)/2.
        EXPECT_NEAR(result.markers[0].px, 20 + (w - 1) / 2.0, 1e-9);
        EXPECT_NEAR(result.markers[0].py, 20 + (h - 1) / 2.0, 1e-9);
      }
    }
  }
  MarkerDetectorConfig larger;
  larger.min_width_px = larger.min_height_px = 7;
  cv::Mat frame(60, 60, CV_8UC1, cv::Scalar(20));
  frame(cv::Rect(20, 20, 6, 6)).setTo(250);
  EXPECT_TRUE(MarkerDetector(larger).Detect(frame).markers.empty());
}

TEST(MarkerDetector, EightConnectedRunsJoinIntoOneBlob) {
  // A ring with diagonal steps and a U shape whose arms meet only at the bottom row.
  cv::Mat frame(40, 40, CV_8UC1, cv::Scalar(10));
  frame(cv::Rect(10, 10, 2, 8)).setTo(200);
  frame(cv::Rect(16, 10, 2, 8)).setTo(200);
  frame(cv::Rect(12, 17, 4, 1)).setTo(200);
  frame.at<std::uint8_t>(18, 18) = 200;  // diagonal neighbour only
  MarkerDetectorConfig config;
  config.auto_threshold = false;
  config.min_fill_ratio = 0.0;
  config.max_aspect_ratio = 10.0;
  const auto result = MarkerDetector(config).Detect(frame);
  ASSERT_EQ(result.blobs, 1);
  ASSERT_EQ(result.markers.size(), 1u);
  EXPECT_EQ(result.markers[0].area_px, 16 + 16 + 4 + 1);
  EXPECT_EQ(result.markers[0].width_px, 9);
  EXPECT_EQ(result.markers[0].height_px, 9);
}

TEST(MarkerDetector, AutoThresholdFollowsExposure) {
  // The same scene at exposures from a third to 1.5 times nominal: the LED saturates at the top
  // end, the floor and glare brighten with it. Fixed 128 loses the LED at the low end; auto keeps
  // it, with no extra marker, at every exposure. (Beyond that the clipped LED no longer outshines
  // the glare by 5x: docs/detection.md, limits.)
  auto scene = FloorWithGlareAndSpecks();
  scene.background = 15.0;
  scene.leds.push_back({201.4, 333.6, 5.0, 200.0, LedProfile::kGaussian});
  MarkerDetector detector;
  for (double gain : {0.35, 0.5, 0.75, 1.0, 1.25, 1.5}) {
    scene.gain = gain;
    const auto result = detector.Detect(RenderScene(scene));
    ASSERT_EQ(result.markers.size(), 1u) << "gain " << gain << " threshold " << result.threshold;
    // Saturation at high gain flattens the top symmetrically; noise at low gain is relatively
    // larger: 0.1 px covers both.
    EXPECT_NEAR(result.markers[0].px, 201.4, 0.1) << "gain " << gain;
    EXPECT_NEAR(result.markers[0].py, 333.6, 0.1) << "gain " << gain;
  }
  MarkerDetectorConfig fixed;
  fixed.auto_threshold = false;
  scene.gain = 0.35;
  EXPECT_TRUE(MarkerDetector(fixed).Detect(RenderScene(scene)).markers.empty());
}

TEST(MarkerDetector, RegionSearchFindsOnlyInsideTheRegion) {
  SyntheticScene scene;
  scene.leds.push_back({100.2, 100.9, 4.0, 250.0, LedProfile::kGaussian});
  scene.leds.push_back({400.6, 300.1, 4.0, 250.0, LedProfile::kGaussian});
  const cv::Mat frame = RenderScene(scene);
  MarkerDetector detector;
  EXPECT_EQ(detector.Detect(frame).markers.size(), 2u);
  const auto result = detector.Detect(frame, cv::Rect(370, 270, 60, 60));
  ASSERT_EQ(result.markers.size(), 1u);
  EXPECT_NEAR(result.markers[0].px, 400.6, 0.1);                                      // noise only, as above
  EXPECT_TRUE(detector.Detect(frame, cv::Rect(600, 400, 500, 500)).markers.empty());  // clipped, empty
}

TEST(MarkerDetector, GlareMaskSuppressesStaticSpots) {
  SyntheticScene scene;
  scene.glares.push_back({200.0, 200.0, 4.0, 4.0, 220.0});  // a lamp reflection as bright as an LED
  GlareMask mask;
  for (int i = 0; i < 20; ++i) {
    scene.seed = 100 + i;
    SyntheticScene moving = scene;
    moving.leds.push_back({50.0 + 20.0 * i, 400.0, 4.0, 250.0, LedProfile::kGaussian});
    mask.Learn(RenderScene(moving), 100);
  }
  mask.Finish();
  EXPECT_TRUE(mask.Contains(200, 200));
  EXPECT_FALSE(mask.Contains(150, 400));  // the moving LED passed here: not static
  scene.leds.push_back({450.5, 100.5, 4.0, 250.0, LedProfile::kGaussian});
  const cv::Mat frame = RenderScene(scene);
  MarkerDetector detector;
  EXPECT_EQ(detector.Detect(frame).markers.size(), 2u);
  detector.SetGlareMask(&mask);
  const auto result = detector.Detect(frame);
  ASSERT_EQ(result.markers.size(), 1u);
  EXPECT_NEAR(result.markers[0].px, 450.5, 0.1);
}

TEST(MarkerDetector, MaxMarkersKeepsTheBrightest) {
  SyntheticScene scene;
  for (int i = 0; i < 6; ++i)
    scene.leds.push_back({50.0 + 90.0 * i, 240.0, 4.0, 100.0 + 25.0 * i, LedProfile::kGaussian});
  MarkerDetectorConfig config;
  config.auto_threshold = false;
  config.threshold = 60;
  config.max_markers = 3;
  const auto result = MarkerDetector(config).Detect(RenderScene(scene));
  ASSERT_EQ(result.markers.size(), 3u);
  EXPECT_NEAR(result.markers[0].px, 500.0, 0.1);
  EXPECT_NEAR(result.markers[1].px, 410.0, 0.1);
  EXPECT_NEAR(result.markers[2].px, 320.0, 0.1);
}

TEST(MarkerDetector, ConvertsAndRejectsFrameTypes) {
  cv::Mat bgr(40, 40, CV_8UC3, cv::Scalar(10, 10, 10));
  bgr(cv::Rect(10, 10, 6, 6)).setTo(cv::Scalar(250, 250, 250));
  auto m = DetectOneMarker(bgr);
  ASSERT_TRUE(m.has_value());
  EXPECT_NEAR(m->px, 12.5, 1e-9);
  cv::Mat wide;
  bgr.convertTo(wide, CV_16UC3, 256.0);
  EXPECT_TRUE(DetectOneMarker(wide).has_value());
  EXPECT_THROW(ToGrey(cv::Mat()), InputError);
  EXPECT_THROW(ToGrey(cv::Mat(4, 4, CV_8UC2)), InputError);
  EXPECT_THROW(MarkerDetector().Detect(cv::Mat(4, 4, CV_8UC3)), InputError);
  MarkerDetectorConfig bad;
  bad.min_width_px = 0;
  EXPECT_THROW(MarkerDetector{bad}, InputError);
  EXPECT_THROW(ParseCentroidMode("mean", "--centroid"), InputError);
}

// Golden fixture: a committed PNG and its expected detections (marker px py width height area),
// written by this detector when the fixture was made and checked by eye against the LED positions
// the image was rendered with (listed in the header of the expected file).
TEST(MarkerDetector, GoldenImage) {
  const std::string dir = std::string(NAVCAL_SOURCE_DIR) + "/tests/fixtures/";
  const cv::Mat frame = cv::imread(dir + "detect_golden.png", cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(frame.empty());
  std::ifstream expected(dir + "detect_golden_expected.txt");
  ASSERT_TRUE(expected.good());
  MarkerDetectorConfig config;
  config.max_markers = 8;
  const auto result = MarkerDetector(config).Detect(ToGrey(frame));
  std::string line;
  std::size_t i = 0;
  while (std::getline(expected, line)) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    double px = 0, py = 0;
    int w = 0, h = 0, area = 0;
    in >> px >> py >> w >> h >> area;
    ASSERT_LT(i, result.markers.size());
    const auto& m = result.markers[i];
    // The text keeps 3 decimals; 2e-3 px is rounding plus float summation order.
    EXPECT_NEAR(m.px, px, 2e-3) << "marker " << i;
    EXPECT_NEAR(m.py, py, 2e-3) << "marker " << i;
    EXPECT_EQ(m.width_px, w);
    EXPECT_EQ(m.height_px, h);
    EXPECT_EQ(m.area_px, area);
    ++i;
  }
  EXPECT_EQ(i, result.markers.size());
}

// The comparison of two detections that must be the same: every figure, exactly.
void ExpectSameDetection(const DetectionResult& a, const DetectionResult& b, const std::string& what) {
  EXPECT_EQ(a.threshold, b.threshold) << what;
  EXPECT_EQ(a.background, b.background) << what;
  ASSERT_EQ(a.markers.size(), b.markers.size()) << what;
  for (std::size_t i = 0; i < a.markers.size(); ++i) {
    const Marker& m = a.markers[i];
    const Marker& n = b.markers[i];
    EXPECT_EQ(m.px, n.px) << what << ", marker " << i;
    EXPECT_EQ(m.py, n.py) << what << ", marker " << i;
    EXPECT_EQ(m.area_px, n.area_px) << what << ", marker " << i;
    EXPECT_EQ(m.width_px, n.width_px) << what << ", marker " << i;
    EXPECT_EQ(m.peak, n.peak) << what << ", marker " << i;
    EXPECT_EQ(m.score, n.score) << what << ", marker " << i;
  }
}

TEST(MarkerDetector, SeededAutoSearchGivesWhatTheWholeLowScanGives) {
  // A detector that has seen a frame seeds the next one's candidates from the blobs at its
  // relative level (docs/detection.md); a fresh detector scans the whole frame at the low level.
  // Sampling the background every frame for both, the two must agree to the last bit, on the
  // bench's frames (1 and 20 LEDs, glare, specks) and on a scene whose exposure jumps so that the
  // seed level is too high for the next frame (the search is then done again lower).
  MarkerDetectorConfig config;
  config.auto_refresh_frames = 1;
  config.max_markers = 44;
  std::vector<cv::Mat> frames = testing::BenchFrames(640, 480, 1, 24);
  for (const auto& f : testing::BenchFrames(1920, 1080, 20, 4)) frames.push_back(f);
  auto scene = FloorWithGlareAndSpecks();
  scene.leds.push_back({201.4, 333.6, 5.0, 200.0, LedProfile::kGaussian});
  for (double gain : {1.0, 0.5, 1.2, 0.35, 1.5}) {
    scene.gain = gain;
    frames.push_back(RenderScene(scene));
  }
  MarkerDetector seeded(config);
  int seeded_frames = 0;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const auto a = seeded.Detect(frames[i]);
    const auto b = MarkerDetector(config).Detect(frames[i]);
    EXPECT_EQ(b.seed_level, 0);
    seeded_frames += a.seed_level > 0;
    ExpectSameDetection(a, b, "frame " + std::to_string(i));
  }
  EXPECT_GT(seeded_frames, static_cast<int>(frames.size()) / 2);
}

TEST(MarkerDetector, DustSpecksOnAGlarePatchLendItNoBrightness) {
  // Three 3x3 specks at full brightness on a dim patch: 27 pixels at 255, more than the robust
  // peak's 12. They give the patch no bright top of its own (no 12 of them hold together), so the
  // LED, not the patch, sets the level, and the patch is no candidate.
  SyntheticScene scene;
  scene.background = 25.0;
  scene.noise_sigma = 2.0;
  scene.leds.push_back({320.3, 240.6, 4.0, 150.0, LedProfile::kGaussian});
  scene.glares.push_back({150.0, 150.0, 15.0, 15.0, 60.0});
  const cv::Mat clean = RenderScene(scene);
  cv::Mat specked = clean.clone();
  for (const cv::Point p : {cv::Point(140, 145), cv::Point(152, 150), cv::Point(146, 158)}) {
    specked(cv::Rect(p.x, p.y, 3, 3)).setTo(255);
  }
  const auto without = MarkerDetector().Detect(clean);
  const auto with = MarkerDetector().Detect(specked);
  ASSERT_EQ(with.markers.size(), 1u);
  EXPECT_NEAR(with.markers[0].px, 320.3, 0.1);  // noise only
  EXPECT_EQ(with.threshold, without.threshold);
  EXPECT_EQ(with.markers[0].px, without.markers.at(0).px);
}

TEST(MarkerDetector, BackgroundIsSampledEveryNFramesAndAtOnceAfterABrightnessStep) {
  // The same scene, new noise every frame: the background is sampled at the first frame and every
  // auto_refresh_frames after; in between, the sparse check holds. A step of exposure (floor
  // 20 -> 26 grey levels) is sampled in the frame it happens, not at the next refresh, and the
  // figures are then those of a fresh detector.
  auto scene = FloorWithGlareAndSpecks();
  scene.background = 20.0;
  scene.specks = 0;  // new seeds draw new specks, and two 4x4 ones side by side make a saturated 5x5 "LED"
  scene.leds.push_back({201.4, 333.6, 5.0, 200.0, LedProfile::kGaussian});
  MarkerDetectorConfig config;
  config.auto_refresh_frames = 8;
  MarkerDetector detector(config);
  for (int f = 0; f < 20; ++f) {
    scene.seed = 100 + static_cast<std::uint64_t>(f);
    const auto r = detector.Detect(RenderScene(scene));
    EXPECT_EQ(r.background_sampled, f % 8 == 0) << "frame " << f;
    ASSERT_EQ(r.markers.size(), 1u) << "frame " << f;
  }
  scene.gain = 1.3;
  scene.seed = 200;
  const cv::Mat stepped = RenderScene(scene);
  const auto r = detector.Detect(stepped);
  EXPECT_TRUE(r.background_sampled);
  ExpectSameDetection(r, MarkerDetector(config).Detect(stepped), "after the step");
  ASSERT_EQ(r.markers.size(), 1u);
  EXPECT_NEAR(r.markers[0].px, 201.4, 0.1);
}

TEST(MarkerDetector, ASlowDriftOfTheFloorIsFollowedWithinTheCheckTolerance) {
  // The floor brightens by 0.25 grey levels a frame (lighting warming up): between refreshes the
  // kept background may lag the frame's own by at most the check's tolerance, max(1, sigma / 2)
  // grey levels, plus the check's own sampling noise (a 256-sample median moves by ~0.1 sigma).
  auto scene = FloorWithGlareAndSpecks();
  scene.specks = 0;  // as above
  scene.leds.push_back({201.4, 333.6, 5.0, 200.0, LedProfile::kGaussian});
  MarkerDetector detector;
  for (int f = 0; f < 48; ++f) {
    scene.background = 20.0 + 0.25 * f;
    scene.seed = 300 + static_cast<std::uint64_t>(f);
    const cv::Mat frame = RenderScene(scene);
    const auto r = detector.Detect(frame);
    const auto fresh = MarkerDetector().Detect(frame);
    const double tolerance = std::max(1.0, 0.5 * fresh.noise_sigma) + 0.3 * fresh.noise_sigma;
    EXPECT_NEAR(r.background, fresh.background, tolerance) << "frame " << f;
    ASSERT_EQ(r.markers.size(), 1u) << "frame " << f;
    EXPECT_NEAR(r.markers[0].px, 201.4, 0.1) << "frame " << f;
  }
}

TEST(MarkerDetector, ARegionSearchDropsABlobItsEdgeCuts) {
  // A window cutting through an LED sees only part of it: its centre would be wrong, so it is not
  // reported (and counted as cut); a window holding it whole, or ending at the frame's edge, does.
  SyntheticScene scene;
  scene.leds.push_back({100.2, 100.9, 4.0, 250.0, LedProfile::kGaussian});
  scene.leds.push_back({3.5, 200.5, 4.0, 250.0, LedProfile::kGaussian});  // against the left edge
  const cv::Mat frame = RenderScene(scene);
  for (bool automatic : {true, false}) {
    MarkerDetectorConfig config;
    config.auto_threshold = automatic;
    MarkerDetector detector(config);
    const auto cut = detector.Detect(frame, cv::Rect(100, 60, 80, 80));
    EXPECT_TRUE(cut.markers.empty()) << "auto " << automatic;
    EXPECT_EQ(cut.cut, 1) << "auto " << automatic;
    const auto whole = detector.Detect(frame, cv::Rect(60, 60, 80, 80));
    ASSERT_EQ(whole.markers.size(), 1u) << "auto " << automatic;
    EXPECT_NEAR(whole.markers[0].px, 100.2, 0.1);
    const auto edge = detector.Detect(frame, cv::Rect(0, 170, 40, 60));
    ASSERT_EQ(edge.markers.size(), 1u) << "auto " << automatic;
    EXPECT_EQ(edge.cut, 0);
  }
}

// The figures of a marker's centre window, from its pixels by plain loops: the window is the blob's
// box grown by weighted_margin_px (clipped to the frame); the background is the mean of its border
// pixels below the threshold; px, py and flux are the sums of (v - background) x column, x row and
// x 1; the shape counts the pixels at or above half and a quarter of the contrast, and at 250. LEDs
// whose window is at most 16 columns wide (read in one SIMD step a row) and wider ones, and windows
// at the frame's right and bottom edges (read the general way), must all give them.
TEST(MarkerDetector, ACentreWindowsFiguresAreThoseOfItsPixels) {
  struct Case {
    double x, y, radius;
  };
  // Gaussian LEDs of sigma = radius / 2 (synthetic_led): centre windows 10 and 14 columns wide (one
  // SIMD step a row), 17 and 25 (wider), and two at the frame's right and bottom edges.
  const std::vector<Case> cases = {{40.3, 30.6, 5.0},  {50.5, 41.2, 7.0},  {60.1, 52.7, 9.5},
                                   {80.8, 70.4, 16.0}, {196.6, 50.3, 6.0}, {100.2, 146.7, 6.0}};
  MarkerDetectorConfig config;
  config.auto_threshold = false;
  config.threshold = 128;
  MarkerDetector detector(config);
  for (const Case& c : cases) {
    SyntheticScene scene;
    scene.width = 200;
    scene.height = 150;
    scene.seed = static_cast<std::uint64_t>(c.x * 10);
    scene.leds.push_back({c.x, c.y, c.radius, 260.0, LedProfile::kGaussian});
    const cv::Mat frame = RenderScene(scene);
    const auto result = detector.Detect(frame);
    ASSERT_EQ(result.markers.size(), 1u) << c.x;
    const Marker& m = result.markers[0];
    // The blob: every pixel at or above the threshold (one LED, a floor at 20 with sigma 2 noise).
    int bx0 = frame.cols, bx1 = -1, by0 = frame.rows, by1 = -1, peak = 0;
    for (int y = 0; y < frame.rows; ++y) {
      for (int x = 0; x < frame.cols; ++x) {
        const int v = frame.at<std::uint8_t>(y, x);
        if (v < config.threshold) continue;
        bx0 = std::min(bx0, x), bx1 = std::max(bx1, x), by0 = std::min(by0, y), by1 = std::max(by1, y);
        peak = std::max(peak, v);
      }
    }
    const int margin = config.weighted_margin_px;
    const int wx0 = std::max(0, bx0 - margin), wx1 = std::min(frame.cols - 1, bx1 + margin);
    const int wy0 = std::max(0, by0 - margin), wy1 = std::min(frame.rows - 1, by1 + margin);
    double border_sum = 0.0;
    int border_n = 0;
    for (int y = wy0; y <= wy1; ++y) {
      for (int x = wx0; x <= wx1; ++x) {
        const int v = frame.at<std::uint8_t>(y, x);
        const bool border = y == wy0 || y == wy1 || x == wx0 || x == wx1;
        if (border && v < config.threshold) border_sum += v, ++border_n;
      }
    }
    ASSERT_GT(border_n, 0);
    const double background = border_sum / border_n;
    const int half_level = static_cast<int>(std::ceil(background + 0.5 * (peak - background)));
    const int quarter_level = static_cast<int>(std::ceil(background + 0.25 * (peak - background)));
    double sw = 0.0, swx = 0.0, swy = 0.0;
    int half = 0, quarter = 0, saturated = 0;
    for (int y = wy0; y <= wy1; ++y) {
      for (int x = wx0; x <= wx1; ++x) {
        const int v = frame.at<std::uint8_t>(y, x);
        sw += v - background, swx += (v - background) * x, swy += (v - background) * y;
        half += v >= half_level, quarter += v >= quarter_level, saturated += v >= 250;
      }
    }
    // The sums are exact integers in the detector and doubles here: they agree to rounding.
    EXPECT_NEAR(m.px, swx / sw, 1e-9) << c.x;
    EXPECT_NEAR(m.py, swy / sw, 1e-9) << c.x;
    EXPECT_NEAR(m.flux, sw, 1e-6) << c.x;
    EXPECT_NEAR(m.contrast, peak - background, 1e-12) << c.x;
    EXPECT_EQ(m.width_px, bx1 - bx0 + 1) << c.x;
    EXPECT_EQ(m.height_px, by1 - by0 + 1) << c.x;
    // The shape from the counts (docs/detection.md, "Ranking"): sharpness x size.
    const double sharpness = std::min(1.0, static_cast<double>(half) / quarter / 0.7);
    const double diameter = 2.0 * std::sqrt(half / M_PI);
    const double size =
        diameter <= config.max_led_diameter_px ? 1.0 : std::pow(config.max_led_diameter_px / diameter, 2);
    EXPECT_NEAR(m.shape, sharpness * size, 1e-12) << c.x;
    EXPECT_NEAR(m.score,
                std::min(1.0, (peak - background) / 255.0) * sharpness * size *
                    (0.8 + 0.2 * std::min(1.0, static_cast<double>(saturated) / half)),
                1e-12)
        << c.x;
  }
}

}  // namespace
}  // namespace navcal::core
