#pragma once

#include <cmath>
#include <string>
#include <vector>

namespace navcal::sim {

/// The chassis: a box seen from above, its mass and where the marker LED sits.
struct BodyConfig {
  double length_m = 0.20;         ///< along the robot's x axis, metres (paper: 200 mm)
  double width_m = 0.20;          ///< along y, metres (paper: 200 mm)
  double height_m = 0.15;         ///< top of the body above the floor, metres (paper: 150 mm)
  double mass_kg = 1.5;           ///< total mass, kg
  double axle_offset_x_m = 0.0;   ///< axle midpoint ahead of the box centre, metres
  double led_offset_x_m = 0.0;    ///< LED ahead of the axle midpoint, metres (default: on it)
  double led_offset_y_m = 0.0;    ///< LED left of the axle midpoint, metres
  double led_height_m = 0.15;     ///< LED above the floor, metres (top of the body)
  double wheel_load_share = 0.4;  ///< share of the weight on each driven wheel (casters carry the rest)
  /// A two-LED marker: the second LED at [x forward, y left] of the axle midpoint, metres, at
  /// led_height_m (e.g. [0.09, 0]: 90 mm ahead); empty: one LED. The direction from the main LED
  /// to this one is the robot's heading in the camera.
  std::vector<double> second_led_offset_m;
  /// The main LED's emitting disc, mm; 0: the scene's led_diameter_mm (3 mm) with one LED, 5 mm
  /// with a second LED (the tracker tells the main LED from the other by its size: LedPairKey::kSize).
  double led_diameter_mm = 0.0;
  double second_led_diameter_mm = 3.0;  ///< the second LED's emitting disc, mm (smaller than the main one)

  bool HasSecondLed() const { return second_led_offset_m.size() == 2; }
};

/// Driven wheels: what the firmware assumes (nominal) and how the real ones differ (UMBmark E_d, E_b).
struct WheelsConfig {
  double radius_m = 0.035;      ///< nominal wheel radius the firmware uses, metres
  double track_m = 0.17;        ///< nominal distance between the wheel contact points, metres
  double radius_scale = 1.0;    ///< true mean radius / nominal radius (scale error), ratio
  double e_d = 1.0007;          ///< UMBmark E_d: true right / left wheel diameter, ratio
  double e_b = 1.002;           ///< UMBmark E_b: true track / nominal track, ratio
  double inertia_kg_m2 = 2e-5;  ///< one wheel's own inertia about its axle, kg m^2
};

/// DC gear motor of one wheel (same model for both).
struct MotorConfig {
  double torque_constant_nm_per_a = 0.0038;  ///< Kt = back-EMF constant, N m/A (V s/rad), at the rotor
  double resistance_ohm = 2.5;               ///< winding resistance, ohm
  double gear_ratio = 100.0;                 ///< rotor turns per wheel turn (paper: 1:100)
  double efficiency = 0.8;                   ///< gearbox efficiency, 0..1
  double rotor_inertia_kg_m2 = 5e-8;         ///< rotor inertia, kg m^2 (reflected: times gear_ratio^2)
  double voltage_limit_v = 6.0;              ///< supply voltage, V
  double viscous_friction_nm_s = 1e-4;       ///< bearing + gearbox viscous loss at the wheel, N m s/rad
};

/// PID speed loop of each wheel, on encoder-derived wheel speed.
struct PidConfig {
  double rate_hz = 100.0;                 ///< control rate, Hz (paper robot: 100 Hz)
  double kp_v_s_per_rad = 0.8;            ///< proportional gain, V per rad/s of wheel speed error
  double ki_v_per_rad = 8.0;              ///< integral gain, V per rad of integrated error
  double kd_v_s2_per_rad = 0.0;           ///< derivative gain, V per rad/s^2
  double feedforward_v_s_per_rad = 0.38;  ///< speed feed-forward, V per rad/s of set wheel speed
  int speed_window = 4;                   ///< encoder speed = counts over this many control periods
  double max_accel_m_s2 = 0.6;            ///< ramp on the commanded linear speed, m/s^2
  double max_angular_accel_rad_s2 = 6.0;  ///< ramp on the commanded turn rate, rad/s^2
};

/// Quadrature encoder on each wheel shaft.
struct EncoderConfig {
  int counts_per_rev = 200;  ///< counts per wheel revolution after quadrature decoding (paper: 200)
};

/// One axis group of the IMU: Gazebo-style noise.
struct ImuAxisConfig {
  double noise_density = 0.0;     ///< white noise density, unit/sqrt(Hz) (discrete sigma = density/sqrt(dt))
  double bias_sigma = 0.0;        ///< per-run constant bias, standard deviation, unit
  double bias_drift_sigma = 0.0;  ///< stationary std of the Gauss-Markov bias drift, unit
  double bias_tau_s = 100.0;      ///< correlation time of the bias drift, seconds
  double scale_sigma = 0.0;       ///< per-run scale factor error, standard deviation, ratio
  double resolution = 0.0;        ///< quantisation step, unit (0 = none)
  double saturation = 1e9;        ///< largest magnitude the sensor reports, unit
};

/// IMU: gyro z (rad/s) and accelerometer x, y (m/s^2) in the robot frame. Defaults: MPU-6050.
struct ImuConfig {
  double rate_hz = 200.0;                                                ///< sample rate, Hz
  ImuAxisConfig gyro{8.7e-5, 0.002, 2e-4, 100.0, 0.002, 1.33e-4, 4.36};  ///< rad/s; 0.005 deg/s/sqrt(Hz)
  ImuAxisConfig accel{0.0039, 0.05, 0.005, 100.0, 0.005, 6.0e-4, 19.6};  ///< m/s^2; 400 ug/sqrt(Hz)
};

/// The robot's own clock against the host's: robot_time = (host_time + offset) * (1 + drift).
struct ClockConfig {
  double offset_s = 7.5;    ///< robot clock reading at host time 0, seconds (booted earlier)
  double drift_ppm = 40.0;  ///< crystal error, parts per million (robot clock runs fast when > 0)
};

/// Telemetry lines the firmware sends.
struct TelemetryConfig {
  double rate_hz = 50.0;  ///< lines per second (robot clock), Hz
  int robot_id = 1;       ///< robot id in every line, 0..999
};

/// The radio link from the robot to the host.
struct RadioConfig {
  double latency_s = 0.008;            ///< fixed part of the delay after the last byte is sent, seconds
  double jitter_s = 0.002;             ///< extra delay |N(0, jitter)|, seconds
  double loss_probability = 0.002;     ///< chance that a line is lost, 0..1
  double corrupt_probability = 0.001;  ///< chance that one byte of a line is replaced, 0..1
  double baud = 57600.0;               ///< link rate, bit/s (10 bits per byte)
  int buffer_bytes = 2048;             ///< transmit buffer; lines that do not fit are dropped, bytes
};

/// A rectangle of the floor with its own wheel friction (a low-friction patch, a carpet strip).
struct FloorRegion {
  double x_min_m = 0.0;              ///< floor frame, metres
  double x_max_m = 0.0;              ///< metres
  double y_min_m = 0.0;              ///< metres
  double y_max_m = 0.0;              ///< metres
  double mu = 0.8;                   ///< wheel-floor friction coefficient inside, ratio
  double rolling_resistance = 0.02;  ///< caster rolling resistance coefficient inside, ratio
};

/// The floor and the field the robot drives in.
struct FloorConfig {
  double field_x_m = 2.23;           ///< field size along floor x, metres (paper: 2230 mm)
  double field_y_m = 1.63;           ///< field size along floor y, metres (paper: 1630 mm)
  bool walls = false;                ///< put walls around the field
  double mu = 0.8;                   ///< wheel-floor friction coefficient outside regions, ratio
  double rolling_resistance = 0.02;  ///< caster rolling resistance coefficient, ratio
  double micro_slip_sigma = 0.0005;  ///< std of the random effective-radius error per wheel, ratio
  double micro_slip_tau_s = 0.5;     ///< correlation time of the micro-slip, seconds
  std::vector<FloorRegion> regions;  ///< later regions win where they overlap
};

/// The simulated robot: body, drive train, firmware, sensors, radio (scenarios/README.md, `robot:`).
struct RobotConfig {
  double step_s = 0.001;  ///< physics time step, seconds (default 1 kHz)
  BodyConfig body;
  WheelsConfig wheels;
  MotorConfig motor;
  PidConfig pid;
  EncoderConfig encoder;
  ImuConfig imu;
  ClockConfig clock;
  TelemetryConfig telemetry;
  RadioConfig radio;
  FloorConfig floor;

  /// Throws core::InputError naming the first field out of its range ("robot.wheels.radius_m:
  /// -1 is not in [0.005, 0.5]"); every simulated robot is built from a validated config.
  void Validate() const;
};

/// The fields of one IMU axis group with their ranges (RobotFields has the pattern).
template <class Visitor, class Axis>
void ImuAxisFields(Visitor& v, Axis& c) {
  v.Number("noise_density", c.noise_density, 0.0, 10.0);
  v.Number("bias_sigma", c.bias_sigma, 0.0, 10.0);
  v.Number("bias_drift_sigma", c.bias_drift_sigma, 0.0, 10.0);
  v.Number("bias_tau_s", c.bias_tau_s, 1e-3, 1e6);
  v.Number("scale_sigma", c.scale_sigma, 0.0, 0.5);
  v.Number("resolution", c.resolution, 0.0, 1.0);
  v.Number("saturation", c.saturation, 1e-3, 1e9);
}

/// The fields of a floor region with their ranges.
template <class Visitor, class Region>
void FloorRegionFields(Visitor& v, Region& r) {
  v.Number("x_min_m", r.x_min_m, -100.0, 100.0);
  v.Number("x_max_m", r.x_max_m, -100.0, 100.0);
  v.Number("y_min_m", r.y_min_m, -100.0, 100.0);
  v.Number("y_max_m", r.y_max_m, -100.0, 100.0);
  v.Number("mu", r.mu, 0.0, 3.0);
  v.Number("rolling_resistance", r.rolling_resistance, 0.0, 1.0);
  v.Require(r.x_max_m > r.x_min_m, "x_max_m", "must be greater than x_min_m");
  v.Require(r.y_max_m > r.y_min_m, "y_max_m", "must be greater than y_min_m");
}

/// Every field of the `robot:` section with its range: the one
/// definition that RobotConfig::Validate() (with core::ConfigCheck) and the scenario reader (with
/// its file reader) both run. `Config` is RobotConfig or const RobotConfig.
template <class Visitor, class Config>
void RobotFields(Visitor& v, Config& config) {
  v.Number("step_s", config.step_s, 1e-4, 0.01);
  v.Section("body", [&](auto& n) {
    auto& c = config.body;
    n.Number("length_m", c.length_m, 0.02, 2.0);
    n.Number("width_m", c.width_m, 0.02, 2.0);
    n.Number("height_m", c.height_m, 0.0, 2.0);
    n.Number("mass_kg", c.mass_kg, 0.05, 100.0);
    n.Number("axle_offset_x_m", c.axle_offset_x_m, -1.0, 1.0);
    n.Number("led_offset_x_m", c.led_offset_x_m, -1.0, 1.0);
    n.Number("led_offset_y_m", c.led_offset_y_m, -1.0, 1.0);
    n.Number("led_height_m", c.led_height_m, 0.0, 2.0);
    n.Number("wheel_load_share", c.wheel_load_share, 0.05, 0.5);
    n.Numbers("second_led_offset_m", c.second_led_offset_m, 0, -1.0, 1.0);
    n.Require(c.second_led_offset_m.empty() || c.second_led_offset_m.size() == 2, "second_led_offset_m",
              "expected [x, y] (metres) or [] (one LED)");
    n.Require(!c.HasSecondLed() || std::hypot(c.second_led_offset_m[0] - c.led_offset_x_m,
                                              c.second_led_offset_m[1] - c.led_offset_y_m) >= 0.01,
              "second_led_offset_m", "must be at least 10 mm from the main LED");
    n.Number("led_diameter_mm", c.led_diameter_mm, 0.0, 100.0);
    n.Number("second_led_diameter_mm", c.second_led_diameter_mm, 0.1, 100.0);
  });
  v.Section("wheels", [&](auto& n) {
    auto& c = config.wheels;
    n.Number("radius_m", c.radius_m, 0.005, 0.5);
    n.Number("track_m", c.track_m, 0.02, 2.0);
    n.Number("radius_scale", c.radius_scale, 0.8, 1.2);
    n.Number("e_d", c.e_d, 0.8, 1.2);
    n.Number("e_b", c.e_b, 0.8, 1.2);
    n.Number("inertia_kg_m2", c.inertia_kg_m2, 1e-8, 1.0);
  });
  v.Section("motor", [&](auto& n) {
    auto& c = config.motor;
    n.Number("torque_constant_nm_per_a", c.torque_constant_nm_per_a, 1e-5, 10.0);
    n.Number("resistance_ohm", c.resistance_ohm, 1e-3, 1000.0);
    n.Number("gear_ratio", c.gear_ratio, 1.0, 10000.0);
    n.Number("efficiency", c.efficiency, 0.05, 1.0);
    n.Number("rotor_inertia_kg_m2", c.rotor_inertia_kg_m2, 0.0, 1e-2);
    n.Number("voltage_limit_v", c.voltage_limit_v, 0.1, 100.0);
    n.Number("viscous_friction_nm_s", c.viscous_friction_nm_s, 0.0, 1.0);
  });
  v.Section("pid", [&](auto& n) {
    auto& c = config.pid;
    n.Number("rate_hz", c.rate_hz, 1.0, 1000.0);
    n.Number("kp_v_s_per_rad", c.kp_v_s_per_rad, 0.0, 1000.0);
    n.Number("ki_v_per_rad", c.ki_v_per_rad, 0.0, 10000.0);
    n.Number("kd_v_s2_per_rad", c.kd_v_s2_per_rad, 0.0, 100.0);
    n.Number("feedforward_v_s_per_rad", c.feedforward_v_s_per_rad, 0.0, 100.0);
    n.Integer("speed_window", c.speed_window, 1, 100);
    n.Number("max_accel_m_s2", c.max_accel_m_s2, 0.01, 100.0);
    n.Number("max_angular_accel_rad_s2", c.max_angular_accel_rad_s2, 0.01, 1000.0);
  });
  v.Section("encoder", [&](auto& n) { n.Integer("counts_per_rev", config.encoder.counts_per_rev, 1, 1000000); });
  v.Section("imu", [&](auto& n) {
    n.Number("rate_hz", config.imu.rate_hz, 1.0, 10000.0);
    n.Section("gyro", [&](auto& a) { ImuAxisFields(a, config.imu.gyro); });
    n.Section("accel", [&](auto& a) { ImuAxisFields(a, config.imu.accel); });
  });
  v.Section("clock", [&](auto& n) {
    n.Number("offset_s", config.clock.offset_s, -1e6, 1e6);
    n.Number("drift_ppm", config.clock.drift_ppm, -10000.0, 10000.0);
  });
  v.Section("telemetry", [&](auto& n) {
    n.Number("rate_hz", config.telemetry.rate_hz, 0.1, 1000.0);
    n.Integer("robot_id", config.telemetry.robot_id, 0, 999);
  });
  v.Section("radio", [&](auto& n) {
    auto& c = config.radio;
    n.Number("latency_s", c.latency_s, 0.0, 10.0);
    n.Number("jitter_s", c.jitter_s, 0.0, 10.0);
    n.Number("loss_probability", c.loss_probability, 0.0, 1.0);
    n.Number("corrupt_probability", c.corrupt_probability, 0.0, 1.0);
    n.Number("baud", c.baud, 300.0, 1e8);
    n.Integer("buffer_bytes", c.buffer_bytes, 256, 1 << 24);
  });
  v.Section("floor", [&](auto& n) {
    auto& c = config.floor;
    n.Number("field_x_m", c.field_x_m, 0.3, 100.0);
    n.Number("field_y_m", c.field_y_m, 0.3, 100.0);
    n.Bool("walls", c.walls);
    n.Number("mu", c.mu, 0.0, 3.0);
    n.Number("rolling_resistance", c.rolling_resistance, 0.0, 1.0);
    n.Number("micro_slip_sigma", c.micro_slip_sigma, 0.0, 0.2);
    n.Number("micro_slip_tau_s", c.micro_slip_tau_s, 1e-3, 1e3);
    FloorRegion region;  // a region read from a file starts with the floor's own friction
    region.mu = c.mu;
    region.rolling_resistance = c.rolling_resistance;
    n.Each("regions", c.regions, region, [](auto& r, auto& item) { FloorRegionFields(r, item); });
  });
}

}  // namespace navcal::sim
