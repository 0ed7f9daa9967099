#include "sim/scenario/scenario.hpp"

#include <set>

#include "sim/scenario/config_reader.hpp"
#include "sim/scenario/scenario_sections.hpp"

namespace navcal::sim {
namespace {

template <typename Config>
void ReadSection(ConfigNode& root, const char* key, Config& config, void (*read)(ConfigNode&, Config&)) {
  ConfigNode node = root.Child(key);
  read(node, config);
  node.Finish();
}

void ReadPaperFigures(ConfigNode& node, PaperFigures& paper) {
  node.Numbers("control_rms_mm", paper.control_rms_mm, 0, 0.0, 1e6);
}

// `robots:`: each entry is `id`, any keys of `robot:` and a `drive:` mapping, merged over the
// top-level sections (read into copies of them, so a key absent from the entry keeps their value).
void ReadRobots(ConfigNode& root, Scenario& s) {
  if (!root.Has("robots")) {
    s.robots = {RobotEntry{s.robot.telemetry.robot_id, s.robot, s.drive}};
    return;
  }
  std::vector<ConfigNode> entries = root.Children("robots");
  if (entries.empty()) root.Fail("robots", "needs at least one robot (or leave `robots:` out for one)");
  std::set<int> ids;
  for (ConfigNode& entry : entries) {
    RobotEntry r{0, s.robot, s.drive};
    if (!entry.Has("id")) entry.Fail("id", "every robot needs its radio id (0..999)");
    entry.Integer("id", r.id, 0, 999);
    if (!ids.insert(r.id).second) entry.Fail("id", "robot id " + std::to_string(r.id) + " is given twice");
    {
      ConfigNode telemetry = entry.Child("telemetry");
      if (telemetry.Has("robot_id")) telemetry.Fail("robot_id", "a robot's radio id is its `id`");
    }
    ReadRobotConfig(entry, r.robot);
    // One physics step for every robot: they share one Box2D world.
    entry.Require(r.robot.step_s == s.robot.step_s, "step_s", "every robot steps with robot.step_s");
    ConfigNode drive = entry.Child("drive");
    ReadDriveConfig(drive, r.drive);
    drive.Finish();
    entry.Finish();
    r.robot.telemetry.robot_id = r.id;
    s.robots.push_back(std::move(r));
  }
  const int robots = static_cast<int>(s.robots.size());
  if (s.scene.robots != SceneConfig{}.robots && s.scene.robots != robots)
    root.Fail("robots", "scene.robots is " + std::to_string(s.scene.robots) + " but " + std::to_string(robots) +
                            " robots are listed (leave scene.robots out)");
  s.robot = s.robots.front().robot;
  s.drive = s.robots.front().drive;
}

// The look of a robot in the camera, from its body: one source for the geometry it is simulated with.
RobotLook LookOf(const BodyConfig& body, const SceneConfig& scene) {
  RobotLook look;
  look.body_length_m = body.length_m;
  look.body_width_m = body.width_m;
  look.body_height_m = body.height_m;
  look.axle_offset_x_m = body.axle_offset_x_m;
  look.led_offset_x_m = body.led_offset_x_m;
  look.led_offset_y_m = body.led_offset_y_m;
  look.led_height_m = body.led_height_m;
  // The main LED of a two-LED marker is bigger (5 mm against 3 mm by default), so that the tracker
  // tells it by its size (core::LedPairKey::kSize).
  constexpr double kMainOfPairDiameterMm = 5.0;
  look.led_diameter_mm = body.led_diameter_mm > 0.0 ? body.led_diameter_mm
                         : body.HasSecondLed()      ? kMainOfPairDiameterMm
                                                    : scene.led_diameter_mm;
  look.second_led_offset_m = body.second_led_offset_m;
  look.second_led_diameter_mm = body.second_led_diameter_mm;
  return look;
}

}  // namespace

std::vector<RobotEntry> SessionRobots(const Scenario& s) {
  std::vector<RobotEntry> robots = {RobotEntry{s.robot.telemetry.robot_id, s.robot, s.drive}};
  for (std::size_t k = 1; k < s.robots.size(); ++k) robots.push_back(s.robots[k]);
  return robots;
}

Scenario LoadScenario(const std::string& path) { return LoadScenario(LoadYamlFile(path), path); }

Scenario LoadScenario(const YAML::Node& yaml, const std::string& file) {
  Scenario scenario;
  ConfigNode root(yaml, file, "");
  root.String("name", scenario.name);
  root.Unsigned("seed", scenario.seed);
  root.Bool("keep_video", scenario.keep_video);
  ReadSection(root, "robot", scenario.robot, &ReadRobotConfig);
  ReadSection(root, "camera", scenario.camera, &ReadCameraConfig);
  ReadSection(root, "scene", scenario.scene, &ReadSceneConfig);
  ReadSection(root, "sensor", scenario.sensor, &ReadSensorConfig);
  ReadSection(root, "detector", scenario.detector, &ReadDetectorConfig);
  ReadSection(root, "calibration", scenario.calibration, &ReadCalibrationProcedureConfig);
  ReadSection(root, "drive", scenario.drive, &ReadDriveConfig);
  ReadSection(root, "paper", scenario.paper, &ReadPaperFigures);
  std::string link = scenario.radio_link == RadioLinkMode::kShared ? "shared" : "per_robot";
  root.Choice("radio_link", link, {"shared", "per_robot"});
  scenario.radio_link = link == "shared" ? RadioLinkMode::kShared : RadioLinkMode::kPerRobot;
  ReadRobots(root, scenario);
  // One track per robot unless the file says otherwise.
  scenario.tracker.max_markers = static_cast<int>(scenario.robots.size());
  ReadSection(root, "tracker", scenario.tracker, &ReadTrackerConfig);
  root.Finish();
  // The robot's geometry has one source, robot.body: the camera draws the body it simulates.
  const BodyConfig& body = scenario.robot.body;
  SceneConfig& scene = scenario.scene;
  scene.body_length_m = body.length_m;
  scene.body_width_m = body.width_m;
  scene.body_height_m = body.height_m;
  scene.axle_offset_x_m = body.axle_offset_x_m;
  scene.led_offset_x_m = body.led_offset_x_m;
  scene.led_offset_y_m = body.led_offset_y_m;
  scene.led_height_m = body.led_height_m;
  if (root.Has("robots")) scene.robots = static_cast<int>(scenario.robots.size());
  scene.robot_looks.clear();
  for (const RobotEntry& r : scenario.robots) scene.robot_looks.push_back(LookOf(r.robot.body, scene));
  return scenario;
}

}  // namespace navcal::sim
