#include "sim/camera/camera.hpp"

#include <cmath>
#include <filesystem>
#include <memory>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "core/detection/marker_detector.hpp"
#include "sim/camera/static_render_file.hpp"

namespace navcal::sim {
namespace {

// One camera per configuration for the whole test program: construction renders the static
// scene (a few hundred ms), frames are cheap.
SimulatedCamera& PaperCamera() {
  static auto camera = std::make_unique<SimulatedCamera>(CameraConfig{}, SceneConfig{}, SensorConfig{}, 7);
  return *camera;
}
SimulatedCamera& PinholeCamera() {
  static auto camera =
      std::make_unique<SimulatedCamera>(WithoutDistortion(CameraConfig{}), SceneConfig{}, SensorConfig{}, 7);
  return *camera;
}

PoseAt Static(core::Pose2 pose) {
  return [pose](int, double) { return pose; };
}

// Poses over the whole field (LED up to ~1 m off the optical axis) and headings.
std::vector<core::Pose2> FieldPoses() {
  std::vector<core::Pose2> poses;
  int k = 0;
  for (double x = 0.2; x < 2.1; x += 0.37)
    for (double y = 0.2; y < 1.5; y += 0.41) poses.push_back({x, y, 0.7 * k++});
  return poses;
}

// Largest centroid error of the default detector against ProjectToImage over FieldPoses.
double WorstLedError(SimulatedCamera& camera) {
  core::MarkerDetector detector;
  double worst = 0.0;
  for (const core::Pose2& pose : FieldPoses()) {
    const cv::Mat frame = camera.Render(0.0, Static(pose));
    const core::DetectionResult result = detector.Detect(frame);
    const auto truth = camera.LedPixel(pose);
    EXPECT_TRUE(truth.has_value());
    EXPECT_EQ(result.markers.size(), 1u) << "at " << pose.x_m << "," << pose.y_m;
    if (!truth || result.markers.size() != 1) continue;
    const double e = std::hypot(result.markers[0].px - truth->x, result.markers[0].py - truth->y);
    worst = std::max(worst, e);
    EXPECT_GE(result.markers[0].width_px, 5);  // the paper's size rule must keep the LED
    EXPECT_GE(result.markers[0].height_px, 5);
  }
  return worst;
}

TEST(SimulatedCamera, LedCentroidMatchesProjectionWithoutDistortion) {
  // 0.1 px (the bound): the LED blob is symmetric about the projected disc centre; what
  // remains is sensor noise on the blob's flanks and the disc's sampling (~0.01 px).
  EXPECT_LT(WorstLedError(PinholeCamera()), 0.1);
}

TEST(SimulatedCamera, LedCentroidMatchesProjectionWithPaperDistortion) {
  // 0.2 px (the bound): distortion also skews the blob slightly across its 9 px.
  EXPECT_LT(WorstLedError(PaperCamera()), 0.2);
}

TEST(SimulatedCamera, DefaultGlareStaysBelowAutoThresholdLedAbove) {
  SimulatedCamera& camera = PaperCamera();
  core::MarkerDetector detector;
  // Include the places where glare lives: the lamps' mirror points and the window patch.
  std::vector<core::Pose2> poses = FieldPoses();
  const cv::Vec3d eye = camera.model().centre_in_floor();
  for (const LampConfig& lamp : SceneConfig{}.lamps) {
    const double s = eye[2] / (eye[2] + lamp.z_mm / 1000.0);  // mirror point between eye and lamp
    const double mx = eye[0] + s * (lamp.x_mm / 1000.0 - eye[0]), my = eye[1] + s * (lamp.y_mm / 1000.0 - eye[1]);
    poses.push_back({mx + 0.25, my, 0.3});  // robot beside the floor glare
    poses.push_back({mx, my, 0.0});         // robot's top under the lamp's reflection
  }
  poses.push_back({1.9, 0.15, 1.0});  // in the window patch
  for (const core::Pose2& pose : poses) {
    const cv::Mat frame = camera.Render(0.0, Static(pose));
    const core::DetectionResult result = detector.Detect(frame);
    const auto led = camera.LedPixel(pose);
    ASSERT_TRUE(led.has_value());
    ASSERT_EQ(result.markers.size(), 1u) << "pose " << pose.x_m << "," << pose.y_m;
    EXPECT_LT(std::hypot(result.markers[0].px - led->x, result.markers[0].py - led->y), 0.5);
    // The glare level away from the LED (beyond its bloom) stays below the threshold. Level: the
    // 5x5 mean, which divides the pixel noise (sigma ~9 grey levels) by 5; single noisy pixels
    // may pass the threshold but are specks the 5 px size rule removes (checked above: one marker).
    cv::Mat level;
    cv::blur(frame, level, cv::Size(5, 5));
    cv::Mat mask = cv::Mat::ones(frame.size(), CV_8UC1);
    cv::circle(mask, cv::Point(int(std::lround(led->x)), int(std::lround(led->y))), 12, cv::Scalar(0), -1);
    double glare_max = 0.0;
    cv::minMaxLoc(level, nullptr, &glare_max, nullptr, nullptr, mask);
    EXPECT_LT(glare_max, result.threshold) << "glare at pose " << pose.x_m << "," << pose.y_m;
  }
}

TEST(SimulatedCamera, EmptySceneHasNoMarker) {
  SceneConfig scene;
  scene.robots = 0;
  SimulatedCamera camera(CameraConfig{}, scene, SensorConfig{}, 3);
  core::MarkerDetector detector;
  const cv::Mat frame = camera.Render(0.0, Static({}));
  EXPECT_TRUE(detector.Detect(frame).markers.empty());
}

// A robot crossing the image at speed v is smeared over v * exposure along its motion.
TEST(SimulatedCamera, MotionBlurElongatesAlongMotion) {
  SensorConfig sensor;
  sensor.exposure_s = 0.02;  // 1.2 m/s for 20 ms: 24 mm, about 7 px of smear
  SimulatedCamera camera(CameraConfig{}, SceneConfig{}, sensor, 5);
  core::MarkerDetector detector;
  const double v = 1.2;
  const core::Pose2 start{0.9, 1.15, 0.0};  // away from the lamps' reflections on the top
  for (const bool along_x : {true, false}) {
    const PoseAt moving = [&](int, double t) {
      return core::Pose2{start.x_m + (along_x ? v * t : 0.0), start.y_m + (along_x ? 0.0 : v * t),
                         along_x ? 0.0 : std::numbers::pi / 2};
    };
    const cv::Mat frame = camera.Render(0.0, moving);
    const auto result = detector.Detect(frame);
    ASSERT_EQ(result.markers.size(), 1u);
    const core::Marker& m = result.markers[0];
    const cv::Mat still = camera.Render(0.0, Static(moving(0, sensor.exposure_s / 2)));
    const auto still_result = detector.Detect(still);
    ASSERT_EQ(still_result.markers.size(), 1u);
    const core::Marker& s = still_result.markers[0];
    // Smear ~7 px: the blob grows by at least 4 px along the motion and by at most 1 px across.
    if (along_x) {
      EXPECT_GE(m.width_px, s.width_px + 4);
      EXPECT_LE(m.height_px, s.height_px + 1);
    } else {
      EXPECT_GE(m.height_px, s.height_px + 4);
      EXPECT_LE(m.width_px, s.width_px + 1);
    }
    // A uniform smear is centred on the pose at mid-exposure; 0.3 px allows the flanks' noise.
    const auto mid = camera.LedPixel(moving(0, sensor.exposure_s / 2));
    ASSERT_TRUE(mid.has_value());
    EXPECT_LT(std::hypot(m.px - mid->x, m.py - mid->y), 0.3);
  }
}

TEST(SimulatedCamera, SameSeedSameDetections) {
  SimulatedCamera a(CameraConfig{}, SceneConfig{}, SensorConfig{}, 11);
  SimulatedCamera b(CameraConfig{}, SceneConfig{}, SensorConfig{}, 11);
  core::MarkerDetector detector;
  for (int k = 0; k < 3; ++k) {
    const PoseAt pose = Static({0.5 + 0.4 * k, 0.7, 0.2 * k});
    const auto ra = detector.Detect(a.Render(0.04 * k, pose));
    const auto rb = detector.Detect(b.Render(0.04 * k, pose));
    ASSERT_EQ(ra.markers.size(), rb.markers.size());
    for (std::size_t i = 0; i < ra.markers.size(); ++i) {
      EXPECT_EQ(ra.markers[i].px, rb.markers[i].px) << "frame " << k;
      EXPECT_EQ(ra.markers[i].py, rb.markers[i].py) << "frame " << k;
    }
  }
}

TEST(SimulatedCamera, SeveralRobotsEachDetected) {
  SceneConfig scene;
  scene.robots = 3;
  SimulatedCamera camera(CameraConfig{}, scene, SensorConfig{}, 9);
  const std::vector<core::Pose2> poses = {{0.4, 0.4, 0.0}, {1.2, 0.9, 1.0}, {1.45, 0.9, 2.0}};  // two side by side
  const cv::Mat frame = camera.Render(0.0, [&](int i, double) { return poses[static_cast<std::size_t>(i)]; });
  core::MarkerDetector detector;
  const auto result = detector.Detect(frame);
  ASSERT_EQ(result.markers.size(), 3u);
  for (const core::Pose2& p : poses) {
    const auto led = camera.LedPixel(p);
    ASSERT_TRUE(led.has_value());
    double best = 1e9;
    for (const auto& m : result.markers) best = std::min(best, std::hypot(m.px - led->x, m.py - led->y));
    EXPECT_LT(best, 0.2);  // the paper-distortion bound
  }
}

TEST(FrameClock, JitterAndDrops) {
  SensorConfig sensor;
  sensor.jitter_s = 0.002;
  sensor.drop_probability = 0.1;
  FrameClock clock(sensor, 1);
  double last = -1.0;
  const int n = 2000;
  double t_last = 0.0;
  for (int i = 0; i < n; ++i) {
    const FrameClock::Tick tick = clock.Next();
    EXPECT_EQ(tick.index, i);
    EXPECT_GT(tick.t_s, last);  // never reordered
    last = t_last = tick.t_s;
  }
  // Drops ~ Binomial(slots, 0.1): about 222 of 2222 slots, sigma 14; allow 5 sigma.
  EXPECT_NEAR(static_cast<double>(clock.dropped()), 222.0, 70.0);
  EXPECT_NEAR(t_last, static_cast<double>(n + clock.dropped() - 1) / sensor.fps, 0.01);  // jitter does not accumulate
}

// A camera built from a saved static render is the same camera: frame for frame, bit for bit.
TEST(SimulatedCamera, StaticRenderFromFileGivesTheSameFrames) {
  const auto dir = std::filesystem::temp_directory_path() / "navcal_static_render_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "paper.bin").string();
  SimulatedCamera fresh(CameraConfig{}, SceneConfig{}, SensorConfig{}, 11);
  WriteStaticRender(path, fresh.static_render());
  const auto rendered = ReadStaticRender(path);
  ASSERT_TRUE(rendered.has_value());
  // The static render depends on the seed (the floor's stains): another seed's is another floor.
  EXPECT_GT(cv::norm(PaperCamera().static_render().radiance, rendered->radiance, cv::NORM_INF), 0.0);
  SimulatedCamera cached(CameraConfig{}, SceneConfig{}, SensorConfig{}, 11, *rendered);
  EXPECT_EQ(cached.renderer_name(), fresh.renderer_name());
  const core::Pose2 pose{1.1, 0.8, 0.4};
  for (int k = 0; k < 3; ++k) {
    const cv::Mat a = fresh.Render(0.04 * k, Static(pose));
    const cv::Mat b = cached.Render(0.04 * k, Static(pose));
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "frame " << k;
  }
  // A cut file is no render (the caller renders instead); a render of another size is refused.
  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 100);
  EXPECT_FALSE(ReadStaticRender(path).has_value());
  CameraConfig small;
  small.width_px = 320;
  EXPECT_THROW(SimulatedCamera(small, SceneConfig{}, SensorConfig{}, 11, *rendered), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace navcal::sim
