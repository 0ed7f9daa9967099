#include "sim/scenario.hpp"

#include "sim/config_reader.hpp"

namespace navcal::sim {

Scenario LoadScenario(const std::string& path) {
  Scenario scenario;
  ConfigNode root(LoadYamlFile(path), path, "");
  root.String("name", scenario.name);
  root.Unsigned("seed", scenario.seed);
  {
    ConfigNode node = root.Child("robot");
    ReadRobotConfig(node, scenario.robot);
    node.Finish();
  }
  {
    ConfigNode node = root.Child("camera");
    ReadCameraConfig(node, scenario.camera);
    node.Finish();
  }
  root.Finish();
  return scenario;
}

}  // namespace navcal::sim
