#include "sim/robot/motor.hpp"

#include <algorithm>

namespace navcal::sim {

double DcGearMotor::ClampVoltage(double voltage_v) const {
  return std::clamp(voltage_v, -config_.voltage_limit_v, config_.voltage_limit_v);
}

double DcGearMotor::Current(double voltage_v, double wheel_rad_s) const {
  const double back_emf_v = config_.torque_constant_nm_per_a * config_.gear_ratio * wheel_rad_s;
  return (ClampVoltage(voltage_v) - back_emf_v) / config_.resistance_ohm;
}

double DcGearMotor::WheelTorque(double voltage_v, double wheel_rad_s) const {
  const double rotor_torque = config_.torque_constant_nm_per_a * Current(voltage_v, wheel_rad_s);
  return config_.efficiency * config_.gear_ratio * rotor_torque - config_.viscous_friction_nm_s * wheel_rad_s;
}

double DcGearMotor::ReflectedInertia() const {
  return config_.rotor_inertia_kg_m2 * config_.gear_ratio * config_.gear_ratio;
}

}  // namespace navcal::sim
