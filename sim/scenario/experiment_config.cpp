#include "sim/scenario/experiment_config.hpp"

#include <algorithm>
#include <cstdio>

#include "core/base/error.hpp"

namespace navcal::sim {
namespace {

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

void ReadCalibrationProcedureConfig(ConfigNode& node, CalibrationProcedureConfig& config) {
  node.Numbers("reference_x_mm", config.reference_x_mm, 0, -1e5, 1e5);
  node.Numbers("reference_y_mm", config.reference_y_mm, 0, -1e5, 1e5);
  if (node.Has("grid")) ReadGrid(node, config);
  if (config.reference_x_mm.size() * config.reference_y_mm.size() < 4) {
    node.Fail("reference_x_mm", "the grid needs at least 4 points");
  }
  node.Integer("control_points", config.control_points, 0, 10000);
  node.Number("control_margin_mm", config.control_margin_mm, 0.0, 1e4);
  node.Number("tape_sigma_mm", config.tape_sigma_mm, 0.0, 100.0);
  node.Integer("frames", config.frames, 1, 1000);
  node.Choice("model", config.model, {"poly", "radial", "auto"});
  std::string order = config.order == 0 ? "auto" : std::to_string(config.order);
  node.Choice("order", order, {"auto", "1", "2", "3", "4", "5", "6", "7", "8"});
  config.order = order == "auto" ? 0 : std::stoi(order);
}

void ReadDriveConfig(ConfigNode& node, DriveConfig& config) {
  node.Numbers("start_mm", config.start_mm, 2, -1e5, 1e5);
  node.Number("start_heading_deg", config.start_heading_deg, -360.0, 360.0);
  node.Numbers("route_x_mm", config.route_x_mm, 0, -1e5, 1e5);
  node.Numbers("route_y_mm", config.route_y_mm, 0, -1e5, 1e5);
  if (config.route_x_mm.size() != config.route_y_mm.size())
    node.Fail("route_y_mm", "needs as many values as route_x_mm");
  node.Number("route_speed_m_s", config.route_speed_m_s, 0.01, 3.0);
  node.Number("operator_distance_m", config.operator_distance_m, 0.0, 10000.0);
  node.Number("operator_max_speed_m_s", config.operator_max_speed_m_s, 0.05, 3.0);
  node.Number("tail_s", config.tail_s, 0.0, 60.0);
}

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

}  // namespace navcal::sim
