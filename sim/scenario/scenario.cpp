#include "sim/scenario/scenario.hpp"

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

}  // namespace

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
  return scenario;
}

}  // namespace navcal::sim
