#include "sim/camera_config.hpp"

namespace navcal::sim {

void ReadCameraConfig(ConfigNode& node, CameraConfig& config) {
  node.Number("height_mm", config.height_mm, 300.0, 20000.0);
}

}  // namespace navcal::sim
