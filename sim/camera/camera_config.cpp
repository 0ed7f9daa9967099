#include "sim/camera/camera_config.hpp"

#include <cmath>
#include <numbers>

namespace navcal::sim {
namespace {

void ReadLensConfig(ConfigNode& n, LensConfig& c) {
  n.Number("fx_px", c.fx_px, 10.0, 1e5);
  n.Number("fy_px", c.fy_px, 10.0, 1e5);
  n.Number("cx_px", c.cx_px, -1e4, 1e5);
  n.Number("cy_px", c.cy_px, -1e4, 1e5);
  n.Number("skew_px", c.skew_px, -1e3, 1e3);
  n.Number("k1", c.k1, -2.0, 2.0);
  n.Number("k2", c.k2, -2.0, 2.0);
  n.Number("k3", c.k3, -2.0, 2.0);
  n.Number("p1", c.p1, -0.1, 0.1);
  n.Number("p2", c.p2, -0.1, 0.1);
  n.Number("s1", c.s1, -0.1, 0.1);
  n.Number("s2", c.s2, -0.1, 0.1);
  n.Number("s3", c.s3, -0.1, 0.1);
  n.Number("s4", c.s4, -0.1, 0.1);
  n.Number("tau_x_rad", c.tau_x_rad, -0.2, 0.2);
  n.Number("tau_y_rad", c.tau_y_rad, -0.2, 0.2);
}

void ReadLamp(ConfigNode& n, LampConfig& c) {
  n.Number("x_mm", c.x_mm, -1e5, 1e5);
  n.Number("y_mm", c.y_mm, -1e5, 1e5);
  n.Number("z_mm", c.z_mm, 100.0, 1e5);
  n.Number("power", c.power, 0.0, 1e3);
  n.Number("glare", c.glare, 0.0, 1e3);
  n.Number("spread_rad", c.spread_rad, 1e-3, 1.0);
  n.Finish();
}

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

}  // namespace

void ReadCameraConfig(ConfigNode& node, CameraConfig& config) {
  node.Integer("width_px", config.width_px, 16, 8192);
  node.Integer("height_px", config.height_px, 16, 8192);
  node.Number("height_mm", config.height_mm, 300.0, 20000.0);
  node.Number("x_mm", config.x_mm, -1e5, 1e5);
  node.Number("y_mm", config.y_mm, -1e5, 1e5);
  node.Number("yaw_deg", config.yaw_deg, -180.0, 180.0);
  node.Number("pitch_deg", config.pitch_deg, -30.0, 30.0);
  node.Number("roll_deg", config.roll_deg, -30.0, 30.0);
  if (node.Has("tilt_deg") || node.Has("tilt_azimuth_deg")) ReadTilt(node, config);
  // The lens fields sit directly in `camera:` (fx_px, k1, ...): one flat section to override.
  LensConfig& lens = config.lens;
  const bool centre_given = node.Has("cx_px") || node.Has("cy_px");
  ReadLensConfig(node, lens);
  if (!centre_given) {
    lens.cx_px = (config.width_px - 1) / 2.0;
    lens.cy_px = (config.height_px - 1) / 2.0;
  }
}

void ReadSceneConfig(ConfigNode& node, SceneConfig& c) {
  node.Number("field_length_mm", c.field_length_mm, 100.0, 1e5);
  node.Number("field_width_mm", c.field_width_mm, 100.0, 1e5);
  node.Number("boundary_width_mm", c.boundary_width_mm, 0.0, 500.0);
  node.Number("boundary_albedo", c.boundary_albedo, 0.0, 1.0);
  node.Number("floor_albedo", c.floor_albedo, 0.0, 1.0);
  node.Number("tile_mm", c.tile_mm, 10.0, 1e4);
  node.Number("tile_variation", c.tile_variation, 0.0, 1.0);
  node.Number("seam_mm", c.seam_mm, 0.0, 100.0);
  node.Number("seam_albedo", c.seam_albedo, 0.0, 1.0);
  node.Integer("stains", c.stains, 0, 10000);
  node.Number("stain_size_mm", c.stain_size_mm, 1.0, 5000.0);
  node.Number("grain", c.grain, 0.0, 1.0);
  node.Number("ambient", c.ambient, 0.0, 1e3);
  if (node.Has("lamps")) {
    std::vector<LampConfig> lamps;
    for (ConfigNode& lamp : node.Children("lamps")) {
      lamps.emplace_back();
      ReadLamp(lamp, lamps.back());
    }
    c.lamps = std::move(lamps);
  }
  // One knob for every lamp's glare (listed or default), on the floor and on the robot's top alike.
  double glare_level = 1.0;
  node.Number("glare_level", glare_level, 0.0, 100.0);
  for (LampConfig& lamp : c.lamps) lamp.glare *= glare_level;
  node.Bool("window", c.window);
  node.Number("window_x_mm", c.window_x_mm, -1e5, 1e5);
  node.Number("window_y_mm", c.window_y_mm, -1e5, 1e5);
  node.Number("window_length_mm", c.window_length_mm, 1.0, 1e5);
  node.Number("window_width_mm", c.window_width_mm, 1.0, 1e5);
  node.Number("window_irradiance", c.window_irradiance, 0.0, 1e3);
  node.Integer("robots", c.robots, 0, 64);
  // The body and LED geometry are the robot's (robot.body.*): LoadScenario copies them here.
  node.Number("top_albedo", c.top_albedo, 0.0, 1.0);
  node.Number("side_albedo", c.side_albedo, 0.0, 1.0);
  node.Number("top_glare", c.top_glare, 0.0, 1e3);
  node.Number("top_glare_spread_rad", c.top_glare_spread_rad, 1e-3, 1.0);
  node.Number("led_diameter_mm", c.led_diameter_mm, 0.1, 100.0);
  node.Number("led_radiance", c.led_radiance, 0.0, 1e9);
  node.Number("led_beam_deg", c.led_beam_deg, 1.0, 179.0);
}

void ReadSensorConfig(ConfigNode& node, SensorConfig& c) {
  node.Number("fps", c.fps, 0.1, 10000.0);
  node.Number("exposure_s", c.exposure_s, 1e-6, 10.0);
  if (c.exposure_s > 1.0 / c.fps) node.Fail("exposure_s", "is longer than one frame period (1 / fps)");
  node.Number("sensitivity_e_per_s", c.sensitivity_e_per_s, 0.0, 1e12);
  node.Number("full_well_e", c.full_well_e, 10.0, 1e7);
  node.Number("gain", c.gain, 0.01, 1000.0);
  node.Number("read_noise_e", c.read_noise_e, 0.0, 1e4);
  node.Bool("shot_noise", c.shot_noise);
  node.Number("gamma", c.gamma, 0.1, 10.0);
  node.Number("contrast", c.contrast, 0.01, 100.0);
  node.Number("brightness", c.brightness, -1.0, 1.0);
  node.Number("vignetting", c.vignetting, 0.0, 0.95);
  node.Number("defocus_sigma_px", c.defocus_sigma_px, 0.0, 20.0);
  node.Number("bloom_fraction", c.bloom_fraction, 0.0, 1.0);
  node.Number("bloom_sigma_px", c.bloom_sigma_px, 0.1, 50.0);
  node.Integer("jpeg_quality", c.jpeg_quality, 0, 100);
  node.Number("jitter_s", c.jitter_s, 0.0, 1.0);
  node.Number("drop_probability", c.drop_probability, 0.0, 0.99);
  node.Integer("max_motion_samples", c.max_motion_samples, 1, 1024);
}

CameraConfig WithoutDistortion(CameraConfig config) {
  LensConfig& l = config.lens;
  l.k1 = l.k2 = l.k3 = l.p1 = l.p2 = l.s1 = l.s2 = l.s3 = l.s4 = l.tau_x_rad = l.tau_y_rad = 0.0;
  return config;
}

}  // namespace navcal::sim
