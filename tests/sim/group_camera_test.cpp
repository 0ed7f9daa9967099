// Several robots in one view: each drawn as it is (LED height, one or two LEDs), the calibration
// procedure with the other robots out of view, and the drive session of scenarios/group_3.yaml.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <set>

#include <gtest/gtest.h>

#include "core/detection/marker_detector.hpp"
#include "core/telemetry/telemetry_protocol.hpp"
#include "sim/camera/camera.hpp"
#include "sim/scenario/experiment.hpp"
#include "sim/scenario/scenario.hpp"

namespace navcal::sim {
namespace {

std::string Group3() { return (std::filesystem::path(NAVCAL_SOURCE_DIR) / "scenarios" / "group_3.yaml").string(); }

RobotLook TwoLedLook(double led_height_m) {
  RobotLook look;
  look.body_height_m = led_height_m;
  look.led_height_m = led_height_m;
  look.axle_offset_x_m = -0.04;
  look.led_diameter_mm = 5.0;
  look.second_led_offset_m = {0.09, 0.0};
  look.second_led_diameter_mm = 3.0;
  return look;
}

// Three robots at LED heights 0.10, 0.15 and 0.20 m, each with a 5 mm main LED on the axle
// midpoint (40 mm behind the box centre) and a 3 mm LED 90 mm ahead: all six LEDs are detected at
// their exact projected pixels (each at its own height), and the main LED is the bigger blob.
TEST(GroupCamera, ThreeRobotsAtTheirLedHeightsWithTwoLedsEach) {
  SceneConfig scene;
  scene.robots = 3;
  scene.robot_looks = {TwoLedLook(0.10), TwoLedLook(0.15), TwoLedLook(0.20)};
  SimulatedCamera camera(CameraConfig{}, scene, SensorConfig{}, 21);
  const std::vector<core::Pose2> poses = {{0.55, 0.5, 0.4}, {1.15, 0.95, 2.1}, {1.75, 1.2, -1.3}};
  const cv::Mat frame = camera.Render(0.0, [&](int i, double) { return poses[static_cast<std::size_t>(i)]; });
  core::MarkerDetector detector;
  const core::DetectionResult found = detector.Detect(frame);
  ASSERT_EQ(found.markers.size(), 6u);
  const auto nearest = [&](const cv::Point2d& p) {
    const core::Marker* best = nullptr;
    for (const auto& m : found.markers)
      if (!best || std::hypot(m.px - p.x, m.py - p.y) < std::hypot(best->px - p.x, best->py - p.y)) best = &m;
    return *best;
  };
  for (int i = 0; i < 3; ++i) {
    const auto main_px = camera.LedPixel(i, poses[static_cast<std::size_t>(i)]);
    const auto second_px = camera.SecondLedPixel(i, poses[static_cast<std::size_t>(i)]);
    ASSERT_TRUE(main_px && second_px);
    const core::Marker main = nearest(*main_px), second = nearest(*second_px);
    // 0.2 px: the paper-distortion bound of one LED (camera_test.cpp); measured: 0.02 px (main),
    // 0.035 px (second) over the field and all headings. The two LEDs lie ~27 px apart, far beyond
    // the blur's reach, and both 60 mm inside the top's edges: an LED within ~30 mm of an edge
    // sits on the step from the dark top to the brighter floor, which pulls its centroid by up to
    // 0.5 px (measured with the box centred on the axle and the second LED 80-90 mm ahead).
    EXPECT_LT(std::hypot(main.px - main_px->x, main.py - main_px->y), 0.2) << "robot " << i;
    EXPECT_LT(std::hypot(second.px - second_px->x, second.py - second_px->y), 0.2) << "robot " << i;
    EXPECT_GT(main.area_px, second.area_px) << "robot " << i << ": the main LED must be the bigger blob";
    // The heights matter: the same floor point seen at another height is pixels away.
    const RobotPlacement at = camera.Appearance(i).Place(poses[static_cast<std::size_t>(i)]);
    const auto at_calibration_height = camera.ProjectToImage({at.led_m[0], at.led_m[1]}, 0.15);
    ASSERT_TRUE(at_calibration_height);
    if (i != 1) {
      EXPECT_GT(std::hypot(at_calibration_height->x - main_px->x, at_calibration_height->y - main_px->y), 1.0);
    }
  }
  // Robot 0 of the old interface is robot 0 of the new one.
  EXPECT_EQ(*camera.LedPixel(poses[0]), *camera.LedPixel(0, poses[0]));
  SceneConfig one;
  EXPECT_FALSE(SimulatedCamera(CameraConfig{}, one, SensorConfig{}, 21).SecondLedPixel(0, poses[0]));
}

// The calibration procedure sees robot 0 alone: the others are parked outside the view, so its
// observations are exactly those of a camera that draws robot 0 only.
TEST(GroupCamera, CalibrationSeesRobotZeroAloneWithTheOthersOutOfView) {
  Scenario s = LoadScenario(Group3());
  s.calibration.reference_x_mm = {500, 1700};
  s.calibration.reference_y_mm = {500, 1100};
  s.calibration.control_points = 1;
  s.calibration.frames = 2;
  ASSERT_EQ(s.scene.robots, 3);
  SimulatedCamera group_camera(s.camera, s.scene, s.sensor, s.seed);
  SceneConfig alone = s.scene;
  alone.robots = 1;
  alone.robot_looks.resize(1);
  SimulatedCamera alone_camera(s.camera, alone, s.sensor, s.seed);
  const CalibrationSession with_group = RunCalibrationSession(s, group_camera);
  const CalibrationSession by_itself = RunCalibrationSession(s, alone_camera);
  ASSERT_EQ(with_group.reference.size(), 4u);
  ASSERT_EQ(by_itself.reference.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(with_group.reference[i].pixel_in_image, by_itself.reference[i].pixel_in_image) << i;
    EXPECT_EQ(with_group.reference[i].frames_led, s.calibration.frames) << i;
  }
  // Robot 0's two LEDs: the brightest is the main one, the other counts as a false marker;
  // nothing else is in view.
  EXPECT_EQ(with_group.false_markers, by_itself.false_markers);
  EXPECT_EQ(with_group.led_frames, with_group.frames);
}

// The whole drive of group_3.yaml (on a small camera: the frames are not under test here, the
// robots are): every robot drives its route and operator drive, the session ends, every robot
// has its truth and all three ids arrive in the lines, and the robots never overlap.
TEST(GroupCamera, Group3DriveEndsWithEveryRobotsTruthAndLines) {
  Scenario s = LoadScenario(Group3());
  ASSERT_EQ(s.robots.size(), 3u);
  s.camera.width_px = 160;
  s.camera.height_px = 120;
  s.camera.lens.fx_px = s.camera.lens.fy_px = 190.0;
  s.camera.lens.cx_px = 79.5;
  s.camera.lens.cy_px = 59.5;
  SimulatedCamera camera(s.camera, s.scene, s.sensor, s.seed);
  std::set<int> ids;
  std::vector<std::size_t> per_robot(1000, 0);
  double closest_m = 1e9, closest_t = 0.0;
  int closest_a = 0, closest_b = 0;
  DriveSink sink;
  sink.frame = [&](const DriveFrame& f) {
    ASSERT_EQ(f.robots.size(), 3u);
    for (std::size_t a = 0; a < 3; ++a)
      for (std::size_t b = a + 1; b < 3; ++b) {
        const double d = std::hypot(f.robots[a].true_pose.x_m - f.robots[b].true_pose.x_m,
                                    f.robots[a].true_pose.y_m - f.robots[b].true_pose.y_m);
        if (d < closest_m) {
          closest_m = d;
          closest_t = f.t_s;
          closest_a = f.robots[a].robot_id;
          closest_b = f.robots[b].robot_id;
        }
      }
  };
  sink.lines = [&](const std::vector<core::ReceivedLine>& lines) {
    for (const auto& line : lines) {
      const auto parsed = core::ParseTelemetryLine(line.text);
      if (!parsed.sample) continue;
      ids.insert(parsed.sample->robot_id);
      ++per_robot[static_cast<std::size_t>(parsed.sample->robot_id)];
    }
  };
  const DriveSession session = RunDriveSession(s, camera, sink);
  std::printf("group_3: %.1f s simulated, closest approach %.3f m (robots %d and %d at %.1f s)\n", session.simulated_s,
              closest_m, closest_a, closest_b, closest_t);
  ASSERT_EQ(session.robots.size(), 3u);
  EXPECT_EQ(ids, (std::set<int>{1, 2, 3}));
  for (const RobotDrive& r : session.robots) {
    std::printf("  robot %d: %.2f m, route ended at %.1f s, %zu truth samples, %zu lines\n", r.robot_id,
                r.path_length_m, r.route_end_s, r.truth.size(), per_robot[static_cast<std::size_t>(r.robot_id)]);
    EXPECT_GT(r.path_length_m, 8.0) << r.robot_id;
    EXPECT_GT(r.truth.size(), 1000u) << r.robot_id;
    EXPECT_GT(per_robot[static_cast<std::size_t>(r.robot_id)], 0.9 * static_cast<double>(r.truth.size()));
  }
  EXPECT_EQ(session.truth.size(), session.robots[0].truth.size());
  EXPECT_LT(session.simulated_s, 100.0);
  EXPECT_GT(session.simulated_s, 50.0);
  // Two 200 mm boxes never overlap (Box2D's slop is millimetres).
  EXPECT_GT(closest_m, 0.19);
}

}  // namespace
}  // namespace navcal::sim
