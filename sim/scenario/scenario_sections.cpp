#include "sim/scenario/scenario_sections.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "core/base/error.hpp"

namespace navcal::sim {
namespace {

// The tilt as one angle t between the optical axis and the vertical and its direction a in the
// camera frame (0: about the camera x axis, like pitch_deg). The axis of rz * down * rx(p) * ry(r)
// (sim/camera/camera_model.cpp) is (sin r, sin p cos r, -cos p cos r), so sin r = sin t sin a and
// tan p = sin t cos a / cos t give exactly that tilt.
void ReadTilt(ConfigNode& n, CameraConfig& c) {
  if (n.Has("pitch_deg") || n.Has("roll_deg")) n.Fail("tilt_deg", "give tilt_deg or pitch_deg and roll_deg, not both");
  if (!n.Has("tilt_deg")) n.Fail("tilt_azimuth_deg", "needs tilt_deg");
  double tilt_deg = 0.0, azimuth_deg = 0.0;
  n.Number("tilt_deg", tilt_deg, 0.0, 30.0);
  n.Number("tilt_azimuth_deg", azimuth_deg, -180.0, 180.0);
  const double t = tilt_deg * std::numbers::pi / 180.0, a = azimuth_deg * std::numbers::pi / 180.0;
  c.roll_deg = std::asin(std::sin(t) * std::sin(a)) * 180.0 / std::numbers::pi;
  c.pitch_deg = std::atan2(std::sin(t) * std::cos(a), std::cos(t)) * 180.0 / std::numbers::pi;
}

// `grid: CxR`: C columns and R rows evenly spaced over the box of reference_x_mm x reference_y_mm
// (the paper's 330..1915 x 472..1259 mm by default), replacing those lists.
void ReadGrid(ConfigNode& node, CalibrationProcedureConfig& config) {
  std::string text;
  node.String("grid", text);
  int columns = 0, rows = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &columns, &x, &rows, &rest) != 3 || (x != 'x' && x != 'X') || columns < 2 ||
      rows < 2 || columns > 100 || rows > 100) {
    node.Fail("grid", "'" + text + "' is not COLUMNSxROWS with 2..100 each, e.g. 6x3");
  }
  const auto spread = [](std::vector<double>& values, int n) {
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    const double a = *lo, b = *hi;
    values.clear();
    for (int i = 0; i < n; ++i) values.push_back(a + (b - a) * i / (n - 1));
  };
  if (config.reference_x_mm.size() < 2 || config.reference_y_mm.size() < 2) {
    node.Fail("grid", "needs reference_x_mm and reference_y_mm to span a box");
  }
  spread(config.reference_x_mm, columns);
  spread(config.reference_y_mm, rows);
}

}  // namespace

void ReadRobotConfig(ConfigNode& node, RobotConfig& config) { RobotFields(node, config); }

void ReadCameraConfig(ConfigNode& node, CameraConfig& config) {
  const bool centre_given = node.Has("cx_px") || node.Has("cy_px");
  if (node.Has("tilt_deg") || node.Has("tilt_azimuth_deg")) ReadTilt(node, config);
  CameraFields(node, config);
  if (!centre_given) {
    config.lens.cx_px = (config.width_px - 1) / 2.0;
    config.lens.cy_px = (config.height_px - 1) / 2.0;
  }
}

void ReadSceneConfig(ConfigNode& node, SceneConfig& config) {
  SceneFields(node, config);
  // One knob for every lamp's glare (listed or default), on the floor and on the robot's top alike.
  double glare_level = 1.0;
  node.Number("glare_level", glare_level, 0.0, 100.0);
  for (LampConfig& lamp : config.lamps) lamp.glare *= glare_level;
}

void ReadSensorConfig(ConfigNode& node, SensorConfig& config) { SensorFields(node, config); }

void ReadCalibrationProcedureConfig(ConfigNode& node, CalibrationProcedureConfig& config) {
  CalibrationProcedureFields(node, config);
  if (node.Has("grid")) ReadGrid(node, config);
  node.Require(config.EnoughReferencePoints(), "reference_x_mm", "the grid needs at least 4 points");
  std::string order = config.order == 0 ? "auto" : std::to_string(config.order);
  node.Choice("order", order, {"auto", "1", "2", "3", "4", "5", "6", "7", "8"});
  config.order = order == "auto" ? 0 : std::stoi(order);
}

void ReadDriveConfig(ConfigNode& node, DriveConfig& config) { DriveFields(node, config); }

void ReadDetectorConfig(ConfigNode& node, core::MarkerDetectorConfig& config) {
  if (node.Has("threshold")) {
    const YAML::Node t = node.Raw("threshold");
    if (t.IsScalar() && t.Scalar() == "auto") {
      config.auto_threshold = true;
    } else {
      int value = 0;
      if (!t.IsScalar() || !YAML::convert<int>::decode(t, value) || value < 1 || value > 255) {
        node.Fail("threshold", "expected auto or a grey level 1..255");
      }
      config.auto_threshold = false;
      config.threshold = value;
    }
  }
  std::string centroid = config.centroid == core::CentroidMode::kWeighted ? "weighted" : "binary";
  node.Choice("centroid", centroid, {"weighted", "binary"});
  config.centroid = centroid == "weighted" ? core::CentroidMode::kWeighted : core::CentroidMode::kBinary;
  node.Integer("min_size_px", config.min_width_px, 1, 1000);
  config.min_height_px = config.min_width_px;
  node.Integer("max_size_px", config.max_width_px, 1, 10000);
  config.max_height_px = config.max_width_px;
  node.Number("min_fill_ratio", config.min_fill_ratio, 0.0, 1.0);
  node.Number("auto_noise_k", config.auto_noise_k, 0.0, 100.0);
  node.Integer("min_peak", config.min_peak, 0, 255);
  try {
    config.Validate();
  } catch (const core::InputError& e) {
    node.Fail("threshold", e.what());
  }
}

void ReadTrackerConfig(ConfigNode& node, core::MarkerTrackerConfig& config) {
  node.Integer("max_markers", config.max_markers, 1, 64);
  node.Section("pair", [&](ConfigNode& n) {
    core::LedPairConfig& pair = config.pair;
    n.Bool("enabled", pair.enabled);
    std::string key = pair.key == core::LedPairKey::kSize ? "size" : "brightness";
    n.Choice("key", key, {"size", "brightness"});
    pair.key = key == "size" ? core::LedPairKey::kSize : core::LedPairKey::kBrightness;
    n.Number("min_distance_px", pair.min_distance_px, 0.0, 1e4);
    n.Number("max_distance_px", pair.max_distance_px, 0.0, 1e4);
    n.Require(pair.max_distance_px > pair.min_distance_px, "max_distance_px", "must be greater than min_distance_px");
  });
  try {
    config.Validate();
  } catch (const core::InputError& e) {
    node.Fail("max_markers", e.what());
  }
}

}  // namespace navcal::sim
