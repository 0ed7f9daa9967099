#pragma once

#include "sim/robot/robot_config.hpp"

namespace navcal::sim {

/// A brushed DC motor behind a gearbox, seen from the wheel shaft. Electrical time constant
/// neglected (L/R is far below the 1 ms step): i = (V - Ke G w) / R, torque = eta G Kt i.
class DcGearMotor {
 public:
  explicit DcGearMotor(const MotorConfig& config) : config_(config) {}

  /// Torque on the wheel shaft, N m, for a commanded voltage (clamped to the supply) at wheel
  /// speed `wheel_rad_s`; includes the viscous loss of bearing and gearbox.
  double WheelTorque(double voltage_v, double wheel_rad_s) const;
  /// Current drawn at that operating point, amperes.
  double Current(double voltage_v, double wheel_rad_s) const;
  /// Rotor inertia seen at the wheel (J_rotor G^2), kg m^2.
  double ReflectedInertia() const;
  /// The voltage clamped to +-voltage_limit_v, volts.
  double ClampVoltage(double voltage_v) const;

 private:
  MotorConfig config_;
};

}  // namespace navcal::sim
