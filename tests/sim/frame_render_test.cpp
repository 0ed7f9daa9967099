// Frames rendered on worker threads are the frames rendered one by one: the read-out of the static
// image under patches equals the read-out of the composed image, a frame depends on its key and
// poses only, and a whole drive gives the same frames, telemetry and truth on 1 and 2 threads.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/core.hpp>

#include "core/io/lossless_video.hpp"
#include "sim/base/random.hpp"
#include "sim/camera/frame_render_queue.hpp"
#include "sim/scenario/experiment.hpp"
#include "sim/scenario/scenario.hpp"

namespace navcal::sim {
namespace {

TEST(SensorReadOut, StaticImageUnderPatchesEqualsTheComposedImage) {
  const SensorConfig config;
  const Sensor sensor(config, 96, 64, 48.0, 32.0, 5);
  RandomStream rng(3, "test.electrons");
  cv::Mat base(64, 96, CV_32FC1);
  for (int v = 0; v < base.rows; ++v)
    for (int u = 0; u < base.cols; ++u)
      base.at<float>(v, u) = static_cast<float>(rng.Uniform(-50.0, 1.2 * config.full_well_e));
  std::vector<ElectronPatch> patches = {
      {cv::Rect(3, 5, 20, 9), {}}, {cv::Rect(70, 40, 26, 24), {}}, {cv::Rect(0, 50, 5, 3), {}}};
  cv::Mat composed = base.clone();
  for (auto& p : patches) {
    p.electrons.create(p.rect.size(), CV_32FC1);
    for (int v = 0; v < p.rect.height; ++v)
      for (int u = 0; u < p.rect.width; ++u) p.electrons.at<float>(v, u) = static_cast<float>(rng.Uniform(0.0, 9000.0));
    p.electrons.copyTo(composed(p.rect));
  }
  for (const std::uint64_t key : {0ull, 1ull, 977ull}) {
    cv::Mat a, b;
    sensor.ReadOut(composed, a, key);
    sensor.ReadOut(base, sensor.NoiseSigma(base), patches, b, key);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << "key " << key;
  }
  cv::Mat k0, k1;
  sensor.ReadOut(composed, k0, 0);
  sensor.ReadOut(composed, k1, 1);
  EXPECT_GT(cv::norm(k0, k1, cv::NORM_L1), 0.0) << "frames with different keys must have different noise";
}

core::Pose2 Driving(double t) { return {0.6 + 0.3 * t, 0.8 + 0.2 * std::sin(2.0 * t), 0.9 * t}; }

TEST(FrameRenderQueue, GivesTheFramesOfOneByOneRenderingInOrderOnAnyNumberOfThreads) {
  const SimulatedCamera camera(CameraConfig{}, SceneConfig{}, SensorConfig{}, 11);
  const PoseAt moving = [](int, double t) { return Driving(t); };
  std::vector<std::uint32_t> expected;
  RenderBuffers buffers;
  for (int k = 0; k < 12; ++k) {
    // Frames 4..6 are still (the cache of the last frame's electrons must not leak into others).
    const PoseAt pose_at = k >= 4 && k <= 6 ? PoseAt([](int, double) { return Driving(1.0); }) : moving;
    expected.push_back(core::PixelChecksum(camera.Render(k, 0.04 * k, pose_at, buffers)));
  }
  for (const int threads : {1, 3}) {
    FrameRenderQueue queue(camera, threads);
    std::vector<std::uint32_t> got;
    for (int k = 0; k < 12; ++k) {
      const PoseAt pose_at = k >= 4 && k <= 6 ? PoseAt([](int, double) { return Driving(1.0); }) : moving;
      queue.Submit(k, 0.04 * k, pose_at);
      if (queue.pending() > 4) got.push_back(core::PixelChecksum(queue.Take()));
    }
    while (queue.pending() > 0) got.push_back(core::PixelChecksum(queue.Take()));
    EXPECT_EQ(got, expected) << threads << " threads";
  }
}

TEST(FrameRenderQueue, PassesARenderingErrorToTake) {
  const SimulatedCamera camera(CameraConfig{}, SceneConfig{}, SensorConfig{}, 11);
  FrameRenderQueue queue(camera, 2);
  queue.Submit(0, 0.0, [](int, double) -> core::Pose2 { throw std::runtime_error("no pose"); });
  EXPECT_THROW(queue.Take(), std::runtime_error);
}

TEST(SimulatedCamera, FastBodyPixelsMatchEverySampleRendering) {
  // Pixels decided from their centre ray (well inside the top face, or clear of the box) against
  // the same frames with every footprint pixel sampled: the same noise key, so only the body's
  // radiance can differ. A grey level of difference is rounding of a radiance off by ~1e-4.
  SimulatedCamera fast(CameraConfig{}, SceneConfig{}, SensorConfig{}, 11);
  SimulatedCamera exact(fast, 11);
  exact.SetFastBody(false);
  RenderBuffers a, b;
  for (int k = 0; k < 6; ++k) {
    const double t = 0.7 * k;
    const PoseAt pose_at = [](int, double time) { return Driving(time); };
    const cv::Mat f = fast.Render(k, t, pose_at, a), e = exact.Render(k, t, pose_at, b);
    cv::Mat diff;
    cv::absdiff(f, e, diff);
    EXPECT_LE(cv::norm(diff, cv::NORM_INF), 1.0) << "frame " << k;
    EXPECT_LE(cv::countNonZero(diff), 20) << "frame " << k;
  }
}

struct DriveRecord {
  std::vector<std::uint32_t> frames;
  std::vector<double> times;
  std::vector<std::string> lines;
  std::vector<double> truth;
};

DriveRecord Drive(const Scenario& s, int threads) {
  SimulatedCamera camera(s.camera, s.scene, s.sensor, s.seed);
  DriveRecord r;
  DriveSink sink;
  sink.frame = [&r](const DriveFrame& f) {
    r.frames.push_back(core::PixelChecksum(f.image));
    r.times.push_back(f.t_s);
  };
  sink.lines = [&r](const std::vector<core::ReceivedLine>& lines) {
    for (const auto& l : lines) r.lines.push_back(std::to_string(l.host_time_s) + " " + l.text);
  };
  const DriveSession session = RunDriveSession(s, camera, sink, threads);
  for (const auto& t : session.truth) r.truth.insert(r.truth.end(), {t.host_time_s, t.true_pose.x_m, t.true_pose.y_m});
  return r;
}

TEST(RunDriveSession, IsTheSameOnOneAndTwoRenderThreads) {
  Scenario s = LoadScenario(std::string(NAVCAL_SOURCE_DIR) + "/scenarios/quick.yaml");
  s.drive.route_x_mm = {500, 900};  // a short drive: the frames, not the route, are under test
  s.drive.route_y_mm = {500, 700};
  const DriveRecord one = Drive(s, 1), two = Drive(s, 2);
  ASSERT_GT(one.frames.size(), 20u);
  EXPECT_EQ(one.frames, two.frames);
  EXPECT_EQ(one.times, two.times);
  EXPECT_EQ(one.lines, two.lines);
  EXPECT_EQ(one.truth, two.truth);
}

}  // namespace
}  // namespace navcal::sim
