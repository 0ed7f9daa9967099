#include "sim/robot/robot_config.hpp"

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/base/error.hpp"
#include "sim/scenario/scenario.hpp"
#include "tests/sim/scenario_text.hpp"

namespace navcal::sim {
namespace {

std::string WriteTemp(const std::string& name, const std::string& text) {
  return test::WriteScenario("robot_config_test", name, text);
}
std::string LoadError(const std::string& text) { return test::ScenarioError("robot_config_test", text); }

TEST(RobotConfig, NestedSectionsOverrideOnlyWhatTheyState) {
  const Scenario s =
      LoadScenario(WriteTemp("ok.yaml",
                             "robot:\n"
                             "  wheels: {e_d: 1.01, e_b: 0.99}\n"
                             "  imu:\n"
                             "    gyro: {noise_density: 0.001}\n"
                             "  radio: {loss_probability: 0.05}\n"
                             "  floor:\n"
                             "    mu: 0.6\n"
                             "    regions:\n"
                             "      - {x_min_m: 0.5, x_max_m: 1.0, y_min_m: 0.2, y_max_m: 0.4, mu: 0.05}\n"));
  const RobotConfig defaults;
  EXPECT_DOUBLE_EQ(s.robot.wheels.e_d, 1.01);
  EXPECT_DOUBLE_EQ(s.robot.wheels.e_b, 0.99);
  EXPECT_DOUBLE_EQ(s.robot.wheels.radius_m, defaults.wheels.radius_m);
  EXPECT_DOUBLE_EQ(s.robot.imu.gyro.noise_density, 0.001);
  EXPECT_DOUBLE_EQ(s.robot.imu.gyro.bias_tau_s, defaults.imu.gyro.bias_tau_s);
  EXPECT_DOUBLE_EQ(s.robot.radio.loss_probability, 0.05);
  ASSERT_EQ(s.robot.floor.regions.size(), 1u);
  EXPECT_DOUBLE_EQ(s.robot.floor.regions[0].mu, 0.05);
  // A region without its own rolling resistance takes the floor's.
  EXPECT_DOUBLE_EQ(s.robot.floor.regions[0].rolling_resistance, defaults.floor.rolling_resistance);
}

TEST(RobotConfig, BadValuesAndUnknownKeysNameTheField) {
  EXPECT_NE(LoadError("robot:\n  wheels:\n    radius_m: -0.03\n").find("robot.wheels.radius_m"), std::string::npos);
  EXPECT_NE(LoadError("robot:\n  motor: {gear_ratio: 0}\n").find("robot.motor.gear_ratio"), std::string::npos);
  EXPECT_NE(LoadError("robot:\n  radio: {loss_probability: 1.5}\n").find("robot.radio.loss_probability"),
            std::string::npos);
  const std::string unknown = LoadError("robot:\n  pid:\n    kp: 1\n");
  EXPECT_NE(unknown.find("robot.pid.kp"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find(":3:"), std::string::npos) << unknown;
  EXPECT_NE(LoadError("robot:\n  imu:\n    gyro: {noise: 1}\n").find("robot.imu.gyro.noise"), std::string::npos);
  EXPECT_NE(LoadError("robot:\n  floor:\n    regions:\n      - {x_min_m: 1, x_max_m: 0.5, y_min_m: 0, y_max_m: 1}\n")
                .find("x_max_m"),
            std::string::npos);
}

}  // namespace
}  // namespace navcal::sim
