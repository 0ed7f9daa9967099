#include "sim/robot/motor.hpp"

#include <gtest/gtest.h>

namespace navcal::sim {
namespace {

TEST(DcGearMotor, StallTorqueNoLoadSpeedAndVoltageLimit) {
  MotorConfig c;
  c.viscous_friction_nm_s = 0.0;
  DcGearMotor motor(c);
  // Stall: eta G Kt V / R.
  const double stall = c.efficiency * c.gear_ratio * c.torque_constant_nm_per_a * c.voltage_limit_v / c.resistance_ohm;
  EXPECT_NEAR(motor.WheelTorque(c.voltage_limit_v, 0.0), stall, 1e-12);
  // No load: the back-EMF cancels the supply at w = V / (Ke G).
  const double no_load = c.voltage_limit_v / (c.torque_constant_nm_per_a * c.gear_ratio);
  EXPECT_NEAR(motor.WheelTorque(c.voltage_limit_v, no_load), 0.0, 1e-12);
  // Commands beyond the supply are clamped.
  EXPECT_DOUBLE_EQ(motor.WheelTorque(100.0, 0.0), stall);
  EXPECT_DOUBLE_EQ(motor.ReflectedInertia(), c.rotor_inertia_kg_m2 * c.gear_ratio * c.gear_ratio);
  // Shorted winding (0 V) brakes a turning wheel.
  EXPECT_LT(motor.WheelTorque(0.0, 5.0), 0.0);
}

}  // namespace
}  // namespace navcal::sim
