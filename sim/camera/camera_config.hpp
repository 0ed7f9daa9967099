#pragma once

#include <vector>

#include "sim/scenario/config_reader.hpp"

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
};

/// Reads the `camera:` section into `config`.
void ReadCameraConfig(ConfigNode& node, CameraConfig& config);
/// Reads the `scene:` section into `config`.
void ReadSceneConfig(ConfigNode& node, SceneConfig& config);
/// Reads the `sensor:` section into `config`.
void ReadSensorConfig(ConfigNode& node, SensorConfig& config);

/// The same camera with every distortion term zeroed (a pinhole with the same intrinsics and pose).
CameraConfig WithoutDistortion(CameraConfig config);

}  // namespace navcal::sim
