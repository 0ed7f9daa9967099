#pragma once

#include <string>
#include <vector>

#include "sim/scenario/config_reader.hpp"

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
};

/// Reads the `robot:` section into `config` (fields absent in the file keep their defaults).
/// Calls Finish() on every nested section it reads; the caller finishes `node` itself.
void ReadRobotConfig(ConfigNode& node, RobotConfig& config);

}  // namespace navcal::sim
