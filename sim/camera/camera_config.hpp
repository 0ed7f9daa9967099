#pragma once

#include <vector>

namespace navcal::sim {

/// Intrinsics and distortion in the OpenCV convention (the 14-parameter model of
/// cv::projectPoints without the rational k4..k6 terms): pixel (0, 0) is the centre of the
/// top-left pixel, normalised coordinates are x/z and y/z of the camera frame, nothing is
/// normalised by the image size. The defaults are the paper-like rig: barrel distortion plus a
/// little of everything that a textbook model leaves out.
struct LensConfig {
  double fx_px = 760.0;       ///< focal length along x, pixels (paper rig: 750..780)
  double fy_px = 760.0;       ///< focal length along y, pixels
  double cx_px = 319.5;       ///< principal point x, pixels (image centre of 640 px: 319.5)
  double cy_px = 239.5;       ///< principal point y, pixels
  double skew_px = 0.0;       ///< u += skew * y_distorted, pixels; 0 for every real camera
  double k1 = -0.2;           ///< radial r^2 (barrel < 0; paper-like -0.15..-0.3)
  double k2 = 0.05;           ///< radial r^4
  double k3 = 0.0;            ///< radial r^6
  double p1 = 0.0006;         ///< tangential (decentring)
  double p2 = -0.0004;        ///< tangential (decentring)
  double s1 = 0.0008;         ///< thin prism x r^2
  double s2 = 0.0;            ///< thin prism x r^4
  double s3 = -0.0006;        ///< thin prism y r^2
  double s4 = 0.0;            ///< thin prism y r^4
  double tau_x_rad = 0.003;   ///< sensor tilt about x (OpenCV tauX), radians
  double tau_y_rad = -0.002;  ///< sensor tilt about y (OpenCV tauY), radians
};

/// The simulated overhead camera: image size, lens, and pose above the floor frame (origin at a
/// field corner, x along the long side, z up). At zero tilt and yaw it looks straight down with
/// the image x axis along floor x and the image y axis along floor -y.
struct CameraConfig {
  int width_px = 640;         ///< image width, pixels (paper: 640)
  int height_px = 480;        ///< image height, pixels (paper: 480)
  double height_mm = 2644.0;  ///< height of the optical centre above the floor, mm (paper: 2644)
  double x_mm = 1115.0;       ///< optical centre above this floor x, mm (middle of a 2230 mm field)
  double y_mm = 815.0;        ///< optical centre above this floor y, mm (middle of a 1630 mm field)
  double yaw_deg = 0.6;       ///< rotation about the optical axis (floor z), degrees
  double pitch_deg = 0.4;     ///< tilt about the camera x axis, degrees (a hand-mounted camera: < 1)
  double roll_deg = -0.3;     ///< tilt about the camera y axis, degrees
  LensConfig lens;            ///< intrinsics and distortion

  /// Throws core::InputError naming the first field out of its range ("camera.FIELD: ...").
  void Validate() const;
};

/// A ceiling lamp: lights the floor and the robots and shows as a specular glare spot.
struct LampConfig {
  double x_mm = 500.0;       ///< floor x, mm
  double y_mm = 400.0;       ///< floor y, mm
  double z_mm = 3000.0;      ///< height above the floor, mm
  double power = 2.5;        ///< diffuse irradiance at 1 m straight below, in units of the ambient light
  double glare = 0.35;       ///< peak radiance of its mirror image on the floor, scene radiance units
  double spread_rad = 0.05;  ///< angular size of the glare lobe (floor roughness), radians
};

/// How one robot looks from above: its box and its one or two LEDs. The scenario loader fills one
/// per robot from its robot.body (sim/scenario/scenario.cpp), so the camera draws each robot as
/// it is simulated.
struct RobotLook {
  double body_length_m = 0.20;              ///< box along the robot's x axis, metres
  double body_width_m = 0.20;               ///< box along y, metres
  double body_height_m = 0.15;              ///< top of the box above the floor, metres
  double axle_offset_x_m = 0.0;             ///< axle midpoint (the pose origin) ahead of the box centre, metres
  double led_offset_x_m = 0.0;              ///< main LED ahead of the axle midpoint, metres
  double led_offset_y_m = 0.0;              ///< main LED left of the axle midpoint, metres
  double led_height_m = 0.15;               ///< both LEDs above the floor, metres
  double led_diameter_mm = 3.0;             ///< emitting disc of the main LED, mm
  std::vector<double> second_led_offset_m;  ///< [x forward, y left] of the axle midpoint, metres; empty: one LED
  double second_led_diameter_mm = 3.0;      ///< emitting disc of the second LED, mm

  bool HasSecondLed() const { return second_led_offset_m.size() == 2; }
};

/// The fields of a RobotLook with their ranges (checked by SceneConfig::Validate; not a file section).
template <class Visitor, class Look>
void RobotLookFields(Visitor& v, Look& c) {
  v.Number("body_length_m", c.body_length_m, 0.02, 2.0);
  v.Number("body_width_m", c.body_width_m, 0.02, 2.0);
  v.Number("body_height_m", c.body_height_m, 0.0, 2.0);
  v.Number("axle_offset_x_m", c.axle_offset_x_m, -1.0, 1.0);
  v.Number("led_offset_x_m", c.led_offset_x_m, -1.0, 1.0);
  v.Number("led_offset_y_m", c.led_offset_y_m, -1.0, 1.0);
  v.Number("led_height_m", c.led_height_m, 0.0, 2.0);
  v.Number("led_diameter_mm", c.led_diameter_mm, 0.1, 100.0);
  v.Numbers("second_led_offset_m", c.second_led_offset_m, 0, -1.0, 1.0);
  v.Require(c.second_led_offset_m.empty() || c.second_led_offset_m.size() == 2, "second_led_offset_m",
            "expected [x, y] or []");
  v.Number("second_led_diameter_mm", c.second_led_diameter_mm, 0.1, 100.0);
}

/// What the camera looks at: the floor with its texture and glare, and the robots.
struct SceneConfig {
  double field_length_mm = 2230.0;  ///< field along floor x, mm (paper: 2230)
  double field_width_mm = 1630.0;   ///< field along floor y, mm (paper: 1630)
  double boundary_width_mm = 25.0;  ///< tape marking the field boundary, mm
  double boundary_albedo = 0.06;    ///< reflectance of the boundary tape, 0..1 (black tape)
  double floor_albedo = 0.35;       ///< mean reflectance of the floor tiles, 0..1
  double tile_mm = 300.0;           ///< floor tile size, mm
  double tile_variation = 0.06;     ///< relative albedo spread between tiles
  double seam_mm = 4.0;             ///< width of the dark seams between tiles, mm
  double seam_albedo = 0.18;        ///< reflectance of the seams
  int stains = 25;                  ///< number of stains on the floor
  double stain_size_mm = 80.0;      ///< typical stain radius, mm
  double grain = 0.04;              ///< relative fine texture noise of the floor
  double ambient = 1.0;             ///< diffuse ambient irradiance (the radiance unit: albedo 1 under ambient is 1)
  std::vector<LampConfig> lamps = {LampConfig{}, LampConfig{1750.0, 1250.0, 3000.0, 2.5, 0.35, 0.05}};
  bool window = true;                  ///< a sunlit window patch on the floor
  double window_x_mm = 1900.0;         ///< window patch centre x, mm
  double window_y_mm = 150.0;          ///< window patch centre y, mm
  double window_length_mm = 500.0;     ///< patch size along x, mm
  double window_width_mm = 350.0;      ///< patch size along y, mm
  double window_irradiance = 0.9;      ///< extra irradiance inside the patch, in ambient units
  int robots = 1;                      ///< robots in view; the pose callback is asked for 0..robots-1
  double body_length_m = 0.20;         ///< robot box along its x axis, metres (paper: 200 mm)
  double body_width_m = 0.20;          ///< robot box along y, metres
  double body_height_m = 0.15;         ///< top of the box above the floor, metres (paper: 150 mm)
  double axle_offset_x_m = 0.0;        ///< axle midpoint (the pose origin) ahead of the box centre, metres
  double top_albedo = 0.12;            ///< reflectance of the robot's top (dark, so the LED stands out)
  double side_albedo = 0.08;           ///< reflectance of the robot's sides
  double top_glare = 0.5;              ///< lamp reflections on the glossy top, relative to those on the floor
  double top_glare_spread_rad = 0.04;  ///< angular size of the reflection on the top, radians
  double led_offset_x_m = 0.0;         ///< LED ahead of the axle midpoint, metres
  double led_offset_y_m = 0.0;         ///< LED left of the axle midpoint, metres
  double led_height_m = 0.15;          ///< LED above the floor, metres (top of the body)
  double led_diameter_mm = 3.0;        ///< emitting disc of the LED, mm (an SMD 1210 LED: about 3)
  double led_radiance = 4000.0;        ///< on-axis radiance, scene units: thousands of times the floor
  double led_beam_deg = 120.0;         ///< full angle at half intensity (ARL-1210UWC: 120)
  /// Robot k's look (k < size); empty, or for robots beyond it: the scalar body_* and led_* fields
  /// above. Filled by the scenario loader from each robot's body.
  std::vector<RobotLook> robot_looks;

  /// Robot `robot_index`'s look: robot_looks[robot_index], or the scalar fields.
  RobotLook Look(int robot_index) const;
  /// Throws core::InputError naming the first field out of its range ("scene.FIELD: ...").
  void Validate() const;
};

/// The image sensor and its electronics: exposure, noise, tone curve, optics blur, timing.
struct SensorConfig {
  double fps = 25.0;                   ///< nominal frame rate, Hz (paper: 25)
  double exposure_s = 0.008;           ///< exposure time, seconds (lowered, as in the paper)
  double sensitivity_e_per_s = 2.0e5;  ///< electrons per second per unit scene radiance
  double full_well_e = 6000.0;         ///< electrons at saturation
  double gain = 1.0;                   ///< analog gain (1: full well maps to full scale)
  double read_noise_e = 6.0;           ///< read noise, electrons rms
  bool shot_noise = true;              ///< Poisson photon noise (Gaussian approximation)
  double gamma = 2.2;                  ///< output = linear^(1/gamma)
  double contrast = 1.35;              ///< slope of the tone curve around mid grey (raised, as in the paper)
  double brightness = -0.12;           ///< offset of the tone curve, fraction of full scale (lowered)
  double vignetting = 0.25;            ///< relative light loss in the image corners
  double defocus_sigma_px = 0.7;       ///< Gaussian blur of the optics, pixels
  double bloom_fraction = 0.5;         ///< share of the charge above full well that spills to neighbours
  double bloom_sigma_px = 1.6;         ///< spread of the spilled charge, pixels
  int jpeg_quality = 0;                ///< 0: off; 1..100: JPEG compression artefacts at this quality
  double jitter_s = 0.001;             ///< rms jitter of frame times, seconds
  double drop_probability = 0.0;       ///< chance that a frame is lost
  int max_motion_samples = 24;         ///< upper bound on sub-frame samples for motion blur

  /// Throws core::InputError naming the first field out of its range ("sensor.FIELD: ...").
  void Validate() const;
};

/// The fields of the `camera:` section (pose, image size and the lens, one flat section) with
/// their ranges: the one definition that Validate() and the scenario reader both run (see
/// sim/robot/robot_config.hpp RobotFields). `tilt_deg` and the default image centre are the
/// reader's (sim/scenario/scenario_sections.cpp).
template <class Visitor, class Config>
void CameraFields(Visitor& v, Config& c) {
  v.Integer("width_px", c.width_px, 16, 8192);
  v.Integer("height_px", c.height_px, 16, 8192);
  v.Number("height_mm", c.height_mm, 300.0, 20000.0);
  v.Number("x_mm", c.x_mm, -1e5, 1e5);
  v.Number("y_mm", c.y_mm, -1e5, 1e5);
  v.Number("yaw_deg", c.yaw_deg, -180.0, 180.0);
  v.Number("pitch_deg", c.pitch_deg, -30.0, 30.0);
  v.Number("roll_deg", c.roll_deg, -30.0, 30.0);
  auto& l = c.lens;
  v.Number("fx_px", l.fx_px, 10.0, 1e5);
  v.Number("fy_px", l.fy_px, 10.0, 1e5);
  v.Number("cx_px", l.cx_px, -1e4, 1e5);
  v.Number("cy_px", l.cy_px, -1e4, 1e5);
  v.Number("skew_px", l.skew_px, -1e3, 1e3);
  v.Number("k1", l.k1, -2.0, 2.0);
  v.Number("k2", l.k2, -2.0, 2.0);
  v.Number("k3", l.k3, -2.0, 2.0);
  v.Number("p1", l.p1, -0.1, 0.1);
  v.Number("p2", l.p2, -0.1, 0.1);
  v.Number("s1", l.s1, -0.1, 0.1);
  v.Number("s2", l.s2, -0.1, 0.1);
  v.Number("s3", l.s3, -0.1, 0.1);
  v.Number("s4", l.s4, -0.1, 0.1);
  v.Number("tau_x_rad", l.tau_x_rad, -0.2, 0.2);
  v.Number("tau_y_rad", l.tau_y_rad, -0.2, 0.2);
}

/// The fields of one lamp of `scene.lamps` with their ranges.
template <class Visitor, class Lamp>
void LampFields(Visitor& v, Lamp& c) {
  v.Number("x_mm", c.x_mm, -1e5, 1e5);
  v.Number("y_mm", c.y_mm, -1e5, 1e5);
  v.Number("z_mm", c.z_mm, 100.0, 1e5);
  v.Number("power", c.power, 0.0, 1e3);
  v.Number("glare", c.glare, 0.0, 1e3);
  v.Number("spread_rad", c.spread_rad, 1e-3, 1.0);
}

/// The fields of the `scene:` section with their ranges (`glare_level` is the reader's: it
/// scales every lamp's glare).
template <class Visitor, class Config>
void SceneFields(Visitor& v, Config& c) {
  v.Number("field_length_mm", c.field_length_mm, 100.0, 1e5);
  v.Number("field_width_mm", c.field_width_mm, 100.0, 1e5);
  v.Number("boundary_width_mm", c.boundary_width_mm, 0.0, 500.0);
  v.Number("boundary_albedo", c.boundary_albedo, 0.0, 1.0);
  v.Number("floor_albedo", c.floor_albedo, 0.0, 1.0);
  v.Number("tile_mm", c.tile_mm, 10.0, 1e4);
  v.Number("tile_variation", c.tile_variation, 0.0, 1.0);
  v.Number("seam_mm", c.seam_mm, 0.0, 100.0);
  v.Number("seam_albedo", c.seam_albedo, 0.0, 1.0);
  v.Integer("stains", c.stains, 0, 10000);
  v.Number("stain_size_mm", c.stain_size_mm, 1.0, 5000.0);
  v.Number("grain", c.grain, 0.0, 1.0);
  v.Number("ambient", c.ambient, 0.0, 1e3);
  v.Each("lamps", c.lamps, LampConfig{}, [](auto& n, auto& lamp) { LampFields(n, lamp); });
  v.Bool("window", c.window);
  v.Number("window_x_mm", c.window_x_mm, -1e5, 1e5);
  v.Number("window_y_mm", c.window_y_mm, -1e5, 1e5);
  v.Number("window_length_mm", c.window_length_mm, 1.0, 1e5);
  v.Number("window_width_mm", c.window_width_mm, 1.0, 1e5);
  v.Number("window_irradiance", c.window_irradiance, 0.0, 1e3);
  v.Integer("robots", c.robots, 0, 64);
  // The body and LED geometry are the robot's (robot.body.*): LoadScenario copies them here.
  v.Number("top_albedo", c.top_albedo, 0.0, 1.0);
  v.Number("side_albedo", c.side_albedo, 0.0, 1.0);
  v.Number("top_glare", c.top_glare, 0.0, 1e3);
  v.Number("top_glare_spread_rad", c.top_glare_spread_rad, 1e-3, 1.0);
  v.Number("led_diameter_mm", c.led_diameter_mm, 0.1, 100.0);
  v.Number("led_radiance", c.led_radiance, 0.0, 1e9);
  v.Number("led_beam_deg", c.led_beam_deg, 1.0, 179.0);
}

/// The fields of the `sensor:` section with their ranges.
template <class Visitor, class Config>
void SensorFields(Visitor& v, Config& c) {
  v.Number("fps", c.fps, 0.1, 10000.0);
  v.Number("exposure_s", c.exposure_s, 1e-6, 10.0);
  v.Require(c.exposure_s <= 1.0 / c.fps, "exposure_s", "is longer than one frame period (1 / fps)");
  v.Number("sensitivity_e_per_s", c.sensitivity_e_per_s, 0.0, 1e12);
  v.Number("full_well_e", c.full_well_e, 10.0, 1e7);
  v.Number("gain", c.gain, 0.01, 1000.0);
  v.Number("read_noise_e", c.read_noise_e, 0.0, 1e4);
  v.Bool("shot_noise", c.shot_noise);
  v.Number("gamma", c.gamma, 0.1, 10.0);
  v.Number("contrast", c.contrast, 0.01, 100.0);
  v.Number("brightness", c.brightness, -1.0, 1.0);
  v.Number("vignetting", c.vignetting, 0.0, 0.95);
  v.Number("defocus_sigma_px", c.defocus_sigma_px, 0.0, 20.0);
  v.Number("bloom_fraction", c.bloom_fraction, 0.0, 1.0);
  v.Number("bloom_sigma_px", c.bloom_sigma_px, 0.1, 50.0);
  v.Integer("jpeg_quality", c.jpeg_quality, 0, 100);
  v.Number("jitter_s", c.jitter_s, 0.0, 1.0);
  v.Number("drop_probability", c.drop_probability, 0.0, 0.99);
  v.Integer("max_motion_samples", c.max_motion_samples, 1, 1024);
}

/// The same camera with every distortion term zeroed (a pinhole with the same intrinsics and pose).
CameraConfig WithoutDistortion(CameraConfig config);

}  // namespace navcal::sim
