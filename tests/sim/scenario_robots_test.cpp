// The `robots:` list of a scenario (several robots on one floor), `radio_link`, `tracker:` and the
// second LED of a body.
#include <string>

#include <gtest/gtest.h>

#include "sim/scenario/scenario.hpp"
#include "tests/sim/scenario_text.hpp"

namespace navcal::sim {
namespace {

Scenario LoadRobots(const std::string& text) {
  return LoadScenario(test::WriteScenario("robots_test", "ok.yaml", text));
}
std::string RobotsLoadError(const std::string& text) { return test::ScenarioError("robots_test", text); }

TEST(ScenarioRobots, WithoutAListTheOneRobotIsRobotsZero) {
  const Scenario s = LoadRobots("robot: {telemetry: {robot_id: 7}}\n");
  ASSERT_EQ(s.robots.size(), 1u);
  EXPECT_EQ(s.robots[0].id, 7);
  EXPECT_EQ(s.robots[0].robot.telemetry.robot_id, 7);
  EXPECT_EQ(s.radio_link, RadioLinkMode::kPerRobot);
  EXPECT_EQ(s.tracker.max_markers, 1);
  EXPECT_FALSE(s.tracker.pair.enabled);
  EXPECT_EQ(s.scene.robots, 1);
  ASSERT_EQ(s.scene.robot_looks.size(), 1u);
  EXPECT_DOUBLE_EQ(s.scene.robot_looks[0].led_diameter_mm, s.scene.led_diameter_mm);
}

TEST(ScenarioRobots, EntriesMergeOverTheRobotAndDriveSections) {
  const Scenario s = LoadRobots(
      "robot:\n"
      "  wheels: {e_d: 1.003, e_b: 1.004}\n"
      "  body: {led_height_m: 0.15, height_m: 0.15}\n"
      "drive:\n"
      "  route_speed_m_s: 0.25\n"
      "  operator_distance_m: 5\n"
      "radio_link: shared\n"
      "robots:\n"
      "  - id: 4\n"
      "  - id: 9\n"
      "    wheels: {e_d: 0.998}\n"
      "    body: {led_height_m: 0.1, second_led_offset_m: [0.09, 0]}\n"
      "    clock: {drift_ppm: -20}\n"
      "    drive: {start_mm: [1000, 800], route_x_mm: [1500], route_y_mm: [800]}\n");
  ASSERT_EQ(s.robots.size(), 2u);
  EXPECT_EQ(s.radio_link, RadioLinkMode::kShared);
  EXPECT_EQ(s.robots[0].id, 4);
  EXPECT_EQ(s.robot.telemetry.robot_id, 4);  // robot mirrors robots[0]
  EXPECT_DOUBLE_EQ(s.robots[0].robot.wheels.e_d, 1.003);
  const RobotEntry& r = s.robots[1];
  EXPECT_EQ(r.id, 9);
  EXPECT_EQ(r.robot.telemetry.robot_id, 9);
  EXPECT_DOUBLE_EQ(r.robot.wheels.e_d, 0.998);  // overridden
  EXPECT_DOUBLE_EQ(r.robot.wheels.e_b, 1.004);  // from robot:
  EXPECT_DOUBLE_EQ(r.robot.body.led_height_m, 0.1);
  EXPECT_DOUBLE_EQ(r.robot.body.height_m, 0.15);
  EXPECT_DOUBLE_EQ(r.robot.clock.drift_ppm, -20.0);
  EXPECT_DOUBLE_EQ(r.drive.route_speed_m_s, 0.25);  // from drive:
  EXPECT_DOUBLE_EQ(r.drive.operator_distance_m, 5.0);
  EXPECT_EQ(r.drive.start_mm, (std::vector<double>{1000, 800}));
  EXPECT_EQ(r.drive.route_x_mm, (std::vector<double>{1500}));
  EXPECT_EQ(s.drive.route_x_mm, DriveConfig{}.route_x_mm);  // robot 0 keeps the drive: section
  // The camera draws each robot as it is; the main LED of a pair is the bigger one.
  EXPECT_EQ(s.scene.robots, 2);
  ASSERT_EQ(s.scene.robot_looks.size(), 2u);
  EXPECT_FALSE(s.scene.robot_looks[0].HasSecondLed());
  EXPECT_TRUE(s.scene.robot_looks[1].HasSecondLed());
  EXPECT_DOUBLE_EQ(s.scene.robot_looks[1].led_height_m, 0.1);
  EXPECT_GT(s.scene.robot_looks[1].led_diameter_mm, s.scene.robot_looks[1].second_led_diameter_mm);
  EXPECT_EQ(s.tracker.max_markers, 2);  // one track per robot by default
}

TEST(ScenarioRobots, TrackerSectionReadsMaxMarkersAndThePair) {
  const Scenario s = LoadRobots(
      "tracker:\n  max_markers: 3\n  pair: {enabled: true, key: brightness, min_distance_px: 10, max_distance_px: "
      "40}\n");
  EXPECT_EQ(s.tracker.max_markers, 3);
  EXPECT_TRUE(s.tracker.pair.enabled);
  EXPECT_EQ(s.tracker.pair.key, core::LedPairKey::kBrightness);
  EXPECT_DOUBLE_EQ(s.tracker.pair.min_distance_px, 10.0);
  EXPECT_DOUBLE_EQ(s.tracker.pair.max_distance_px, 40.0);
  EXPECT_NE(RobotsLoadError("tracker:\n  pair: {key: colour}\n").find("tracker.pair.key"), std::string::npos);
  EXPECT_NE(RobotsLoadError("tracker:\n  pair: {min_distance_px: 50, max_distance_px: 40}\n").find("max_distance_px"),
            std::string::npos);
  EXPECT_NE(RobotsLoadError("tracker:\n  gate: 3\n").find("unknown key 'tracker.gate'"), std::string::npos);
}

// Every error names the file, the line of the key and its path.
TEST(ScenarioRobots, BadEntriesNameFileLineAndKey) {
  const auto expect = [](const std::string& text, const std::string& line, const std::string& what) {
    const std::string e = RobotsLoadError(text);
    EXPECT_NE(e.find("bad.yaml:" + line + ":"), std::string::npos) << e;
    EXPECT_NE(e.find(what), std::string::npos) << e;
  };
  expect("robots:\n  - id: 1\n  - id: 2\n    wheels: {e_dd: 1}\n", "4", "unknown key 'robots[1].wheels.e_dd'");
  expect("robots:\n  - id: 1\n  - id: 1000\n", "3", "robots[1].id: 1000 is out of range");
  expect("robots:\n  - id: 1\n  - id: -1\n", "3", "robots[1].id");
  expect("robots:\n  - id: 3\n  - id: 3\n", "3", "robots[1].id: robot id 3 is given twice");
  expect("robots:\n  - id: 3\n  - wheels: {e_d: 1}\n", "3", "robots[1].id: every robot needs");
  expect("robots:\n  - id: 3\n    colour: red\n", "3", "unknown key 'robots[0].colour'");
  expect("robots:\n  - id: 3\n    drive: {start_mm: [1]}\n", "3", "robots[0].drive.start_mm");
  expect("robots:\n  - id: 3\n    drive: {speed: 1}\n", "3", "unknown key 'robots[0].drive.speed'");
  expect("robots:\n  - id: 3\n    telemetry: {robot_id: 3}\n", "3", "robots[0].telemetry.robot_id");
  expect("robots:\n  - id: 3\n    step_s: 0.002\n", "3", "robots[0].step_s");
  expect("robots:\n  - id: 3\n    body: {led_height_m: 5}\n", "3", "robots[0].body.led_height_m");
  expect("robots: []\n", "1", "robots: needs at least one robot");
  expect("robots: {id: 3}\n", "1", "robots: expected a list");
  expect("radio_link: both\n", "1", "radio_link: 'both' is not one of shared, per_robot");
  expect("scene: {robots: 3}\nrobots:\n  - id: 1\n  - id: 2\n", "2", "robots: scene.robots is 3");
}

TEST(ScenarioRobots, SecondLedOffsetIsTwoNumbersAwayFromTheMainLed) {
  const Scenario s = LoadRobots("robot:\n  body: {second_led_offset_m: [0.08, 0.01]}\n");
  EXPECT_EQ(s.robot.body.second_led_offset_m, (std::vector<double>{0.08, 0.01}));
  EXPECT_TRUE(s.scene.robot_looks[0].HasSecondLed());
  EXPECT_DOUBLE_EQ(s.scene.robot_looks[0].led_diameter_mm, 5.0);  // the default main LED of a pair
  EXPECT_DOUBLE_EQ(s.scene.robot_looks[0].second_led_diameter_mm, 3.0);
  const Scenario empty = LoadRobots("robot:\n  body: {second_led_offset_m: []}\n");
  EXPECT_FALSE(empty.robot.body.HasSecondLed());
  EXPECT_NE(RobotsLoadError("robot:\n  body: {second_led_offset_m: [0.08]}\n").find("robot.body.second_led_offset_m"),
            std::string::npos);
  EXPECT_NE(RobotsLoadError("robot:\n  body: {second_led_offset_m: [0.001, 0]}\n").find("at least 10 mm"),
            std::string::npos);
  // A robot of a group drops the second LED of `robot:` with an empty list.
  const Scenario group = LoadRobots(
      "robot:\n  body: {second_led_offset_m: [0.08, 0]}\nrobots:\n  - id: 1\n  - id: 2\n    body: "
      "{second_led_offset_m: []}\n");
  EXPECT_TRUE(group.robots[0].robot.body.HasSecondLed());
  EXPECT_FALSE(group.robots[1].robot.body.HasSecondLed());
}

TEST(ScenarioRobots, SessionRobotsHearEditsOfRobotAndDriveAfterLoading) {
  Scenario s = LoadRobots("robots:\n  - id: 5\n  - id: 6\n");
  s.drive.route_speed_m_s = 0.2;
  const std::vector<RobotEntry> robots = SessionRobots(s);
  ASSERT_EQ(robots.size(), 2u);
  EXPECT_EQ(robots[0].id, 5);
  EXPECT_DOUBLE_EQ(robots[0].drive.route_speed_m_s, 0.2);
  EXPECT_EQ(robots[1].id, 6);
  EXPECT_EQ(SessionRobots(Scenario{}).size(), 1u);  // built in code: the one robot
}

}  // namespace
}  // namespace navcal::sim
