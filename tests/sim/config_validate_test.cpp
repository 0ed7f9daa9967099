// Configs built in code are checked like configs read from a file: Validate() names the field
// and its bad value, and whoever builds a component from a config calls it.
#include <string>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "sim/camera/camera.hpp"
#include "sim/robot/robot_simulation.hpp"
#include "sim/scenario/experiment_config.hpp"

namespace navcal::sim {
namespace {

std::string ErrorOf(const auto& config) {
  try {
    config.Validate();
  } catch (const core::InputError& e) {
    return e.what();
  }
  return {};
}

TEST(ConfigValidate, DefaultsAreValid) {
  EXPECT_EQ(ErrorOf(RobotConfig{}), "");
  EXPECT_EQ(ErrorOf(CameraConfig{}), "");
  EXPECT_EQ(ErrorOf(SceneConfig{}), "");
  EXPECT_EQ(ErrorOf(SensorConfig{}), "");
  EXPECT_EQ(ErrorOf(CalibrationProcedureConfig{}), "");
  EXPECT_EQ(ErrorOf(DriveConfig{}), "");
}

TEST(ConfigValidate, TheMessageNamesTheFieldAndItsValue) {
  RobotConfig robot;
  robot.wheels.radius_m = -1.0;
  EXPECT_EQ(ErrorOf(robot), "robot.wheels.radius_m: -1 is not in [0.005, 0.5]");
  robot = RobotConfig{};
  robot.imu.gyro.bias_tau_s = 0.0;
  EXPECT_EQ(ErrorOf(robot), "robot.imu.gyro.bias_tau_s: 0 is not in [0.001, 1e+06]");
  robot = RobotConfig{};
  robot.floor.regions.push_back({0.5, 0.2, 0.0, 1.0, 0.3, 0.02});
  EXPECT_EQ(ErrorOf(robot), "robot.floor.regions[0].x_max_m: must be greater than x_min_m");

  CameraConfig camera;
  camera.lens.k1 = 7.0;
  EXPECT_EQ(ErrorOf(camera), "camera.k1: 7 is not in [-2, 2]");
  SensorConfig sensor;
  sensor.exposure_s = 0.5;  // longer than a 25 Hz frame
  EXPECT_EQ(ErrorOf(sensor), "sensor.exposure_s: is longer than one frame period (1 / fps)");
  DriveConfig drive;
  drive.route_y_mm.pop_back();
  EXPECT_EQ(ErrorOf(drive), "drive.route_y_mm: needs as many values as route_x_mm");
  CalibrationProcedureConfig calibration;
  calibration.model = "cubic";
  EXPECT_EQ(ErrorOf(calibration), "calibration.model: 'cubic' is not one of the allowed values");
}

TEST(ConfigValidate, NotANumberIsOutOfEveryRange) {
  SceneConfig scene;
  scene.floor_albedo = std::nan("");
  EXPECT_EQ(ErrorOf(scene), "scene.floor_albedo: nan is not in [0, 1]");
}

TEST(ConfigValidate, ComponentsRefuseABadConfig) {
  RobotConfig robot;
  robot.step_s = 1.0;
  EXPECT_THROW(RobotSimulation(robot, 1, core::Pose2{}), core::InputError);
  CameraConfig camera;
  camera.width_px = 4;
  EXPECT_THROW(SimulatedCamera(camera, SceneConfig{}, SensorConfig{}, 1), core::InputError);
}

}  // namespace
}  // namespace navcal::sim
