#include "sim/robot/robot_config.hpp"

namespace navcal::sim {
namespace {

void ReadImuAxis(ConfigNode& node, ImuAxisConfig& c) {
  node.Number("noise_density", c.noise_density, 0.0, 10.0);
  node.Number("bias_sigma", c.bias_sigma, 0.0, 10.0);
  node.Number("bias_drift_sigma", c.bias_drift_sigma, 0.0, 10.0);
  node.Number("bias_tau_s", c.bias_tau_s, 1e-3, 1e6);
  node.Number("scale_sigma", c.scale_sigma, 0.0, 0.5);
  node.Number("resolution", c.resolution, 0.0, 1.0);
  node.Number("saturation", c.saturation, 1e-3, 1e9);
  node.Finish();
}

void ReadRegion(ConfigNode& node, FloorRegion& r) {
  node.Number("x_min_m", r.x_min_m, -100.0, 100.0);
  node.Number("x_max_m", r.x_max_m, -100.0, 100.0);
  node.Number("y_min_m", r.y_min_m, -100.0, 100.0);
  node.Number("y_max_m", r.y_max_m, -100.0, 100.0);
  node.Number("mu", r.mu, 0.0, 3.0);
  node.Number("rolling_resistance", r.rolling_resistance, 0.0, 1.0);
  if (r.x_max_m <= r.x_min_m) node.Fail("x_max_m", "must be greater than x_min_m");
  if (r.y_max_m <= r.y_min_m) node.Fail("y_max_m", "must be greater than y_min_m");
  node.Finish();
}

}  // namespace

void ReadRobotConfig(ConfigNode& node, RobotConfig& config) {
  node.Number("step_s", config.step_s, 1e-4, 0.01);
  {
    ConfigNode n = node.Child("body");
    BodyConfig& c = config.body;
    n.Number("length_m", c.length_m, 0.02, 2.0);
    n.Number("width_m", c.width_m, 0.02, 2.0);
    n.Number("height_m", c.height_m, 0.0, 2.0);
    n.Number("mass_kg", c.mass_kg, 0.05, 100.0);
    n.Number("axle_offset_x_m", c.axle_offset_x_m, -1.0, 1.0);
    n.Number("led_offset_x_m", c.led_offset_x_m, -1.0, 1.0);
    n.Number("led_offset_y_m", c.led_offset_y_m, -1.0, 1.0);
    n.Number("led_height_m", c.led_height_m, 0.0, 2.0);
    n.Number("wheel_load_share", c.wheel_load_share, 0.05, 0.5);
    n.Finish();
  }
  {
    ConfigNode n = node.Child("wheels");
    WheelsConfig& c = config.wheels;
    n.Number("radius_m", c.radius_m, 0.005, 0.5);
    n.Number("track_m", c.track_m, 0.02, 2.0);
    n.Number("radius_scale", c.radius_scale, 0.8, 1.2);
    n.Number("e_d", c.e_d, 0.8, 1.2);
    n.Number("e_b", c.e_b, 0.8, 1.2);
    n.Number("inertia_kg_m2", c.inertia_kg_m2, 1e-8, 1.0);
    n.Finish();
  }
  {
    ConfigNode n = node.Child("motor");
    MotorConfig& c = config.motor;
    n.Number("torque_constant_nm_per_a", c.torque_constant_nm_per_a, 1e-5, 10.0);
    n.Number("resistance_ohm", c.resistance_ohm, 1e-3, 1000.0);
    n.Number("gear_ratio", c.gear_ratio, 1.0, 10000.0);
    n.Number("efficiency", c.efficiency, 0.05, 1.0);
    n.Number("rotor_inertia_kg_m2", c.rotor_inertia_kg_m2, 0.0, 1e-2);
    n.Number("voltage_limit_v", c.voltage_limit_v, 0.1, 100.0);
    n.Number("viscous_friction_nm_s", c.viscous_friction_nm_s, 0.0, 1.0);
    n.Finish();
  }
  {
    ConfigNode n = node.Child("pid");
    PidConfig& c = config.pid;
    n.Number("rate_hz", c.rate_hz, 1.0, 1000.0);
    n.Number("kp_v_s_per_rad", c.kp_v_s_per_rad, 0.0, 1000.0);
    n.Number("ki_v_per_rad", c.ki_v_per_rad, 0.0, 10000.0);
    n.Number("kd_v_s2_per_rad", c.kd_v_s2_per_rad, 0.0, 100.0);
    n.Number("feedforward_v_s_per_rad", c.feedforward_v_s_per_rad, 0.0, 100.0);
    n.Integer("speed_window", c.speed_window, 1, 100);
    n.Number("max_accel_m_s2", c.max_accel_m_s2, 0.01, 100.0);
    n.Number("max_angular_accel_rad_s2", c.max_angular_accel_rad_s2, 0.01, 1000.0);
    n.Finish();
  }
  {
    ConfigNode n = node.Child("encoder");
    n.Integer("counts_per_rev", config.encoder.counts_per_rev, 1, 1000000);
    n.Finish();
  }
  {
    ConfigNode n = node.Child("imu");
    n.Number("rate_hz", config.imu.rate_hz, 1.0, 10000.0);
    ConfigNode gyro = n.Child("gyro");
    ReadImuAxis(gyro, config.imu.gyro);
    ConfigNode accel = n.Child("accel");
    ReadImuAxis(accel, config.imu.accel);
    n.Finish();
  }
  {
    ConfigNode n = node.Child("clock");
    n.Number("offset_s", config.clock.offset_s, -1e6, 1e6);
    n.Number("drift_ppm", config.clock.drift_ppm, -10000.0, 10000.0);
    n.Finish();
  }
  {
    ConfigNode n = node.Child("telemetry");
    n.Number("rate_hz", config.telemetry.rate_hz, 0.1, 1000.0);
    n.Integer("robot_id", config.telemetry.robot_id, 0, 999);
    n.Finish();
  }
  {
    ConfigNode n = node.Child("radio");
    RadioConfig& c = config.radio;
    n.Number("latency_s", c.latency_s, 0.0, 10.0);
    n.Number("jitter_s", c.jitter_s, 0.0, 10.0);
    n.Number("loss_probability", c.loss_probability, 0.0, 1.0);
    n.Number("corrupt_probability", c.corrupt_probability, 0.0, 1.0);
    n.Number("baud", c.baud, 300.0, 1e8);
    n.Integer("buffer_bytes", c.buffer_bytes, 256, 1 << 24);
    n.Finish();
  }
  {
    ConfigNode n = node.Child("floor");
    FloorConfig& c = config.floor;
    n.Number("field_x_m", c.field_x_m, 0.3, 100.0);
    n.Number("field_y_m", c.field_y_m, 0.3, 100.0);
    n.Bool("walls", c.walls);
    n.Number("mu", c.mu, 0.0, 3.0);
    n.Number("rolling_resistance", c.rolling_resistance, 0.0, 1.0);
    n.Number("micro_slip_sigma", c.micro_slip_sigma, 0.0, 0.2);
    n.Number("micro_slip_tau_s", c.micro_slip_tau_s, 1e-3, 1e3);
    if (n.Has("regions")) {
      c.regions.clear();
      for (ConfigNode& r : n.Children("regions")) {
        FloorRegion region;
        region.mu = c.mu;
        region.rolling_resistance = c.rolling_resistance;
        ReadRegion(r, region);
        c.regions.push_back(region);
      }
    }
    n.Finish();
  }
}

}  // namespace navcal::sim
