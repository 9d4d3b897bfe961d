// Motors (first-order lag up and down, stop and restart of a sensorless ESC, the idle floor) and
// the battery (sag under load, discharge).
#include <gtest/gtest.h>

#include <cmath>

#include "tools/plant/Battery.hpp"
#include "tools/plant/Motor.hpp"
#include "tools/plant/Quadrotor.hpp"

namespace qrecover::plant {
namespace {

constexpr double kNominal = 16.0;

void run(Motor& motor, double duration_s, double dt_s = 1e-4) {
  const int steps = static_cast<int>(std::llround(duration_s / dt_s));
  for (int i = 0; i < steps; ++i) {
    motor.step(dt_s, kNominal);
  }
}

TEST(Motor, SpeedsUpWithTheUpTimeConstant) {
  const MotorParams p;
  Motor motor(p);
  motor.setSpeedRadS(200.0);
  motor.setCommand(0.8);
  const double target = motor.targetSpeedRadS(kNominal);
  EXPECT_NEAR(target, 0.8 * p.maxSpeedRadS(), 1e-9);
  run(motor, p.time_constant_up_s);
  EXPECT_NEAR((motor.speedRadS() - 200.0) / (target - 200.0), 1.0 - std::exp(-1.0), 1e-6);
}

TEST(Motor, SlowsDownWithTheDownTimeConstant) {
  const MotorParams p;
  Motor motor(p);
  motor.setSpeedRadS(2500.0);
  motor.setCommand(0.3);
  const double target = motor.targetSpeedRadS(kNominal);
  run(motor, p.time_constant_down_s);
  EXPECT_NEAR((2500.0 - motor.speedRadS()) / (2500.0 - target), 1.0 - std::exp(-1.0), 1e-6);
}

TEST(Motor, TargetScalesWithBatteryVoltage) {
  Motor motor{MotorParams{}};
  motor.setCommand(0.5);
  EXPECT_NEAR(motor.targetSpeedRadS(14.0) / motor.targetSpeedRadS(16.0), 14.0 / 16.0, 1e-12);
}

TEST(Motor, AStoppedMotorRestartsOnlyAfterTheDelay) {
  const MotorParams p;
  Motor motor(p);
  motor.setSpeedRadS(0.06 * p.maxSpeedRadS());
  motor.setCommand(0.0);
  run(motor, 0.2);  // coasts below the stop speed: stopped
  EXPECT_TRUE(motor.stopped());
  EXPECT_EQ(motor.speedRadS(), 0.0);
  motor.setCommand(0.3);
  run(motor, p.restart_delay_s - 0.002);
  EXPECT_TRUE(motor.stopped());
  EXPECT_EQ(motor.speedRadS(), 0.0);
  run(motor, 0.012);
  EXPECT_FALSE(motor.stopped());
  EXPECT_GT(motor.speedRadS(), 0.0);
  run(motor, 0.2);
  EXPECT_NEAR(motor.speedRadS(), motor.targetSpeedRadS(kNominal), 1.0);
}

TEST(Motor, TheIdleFloorNeverStopsIt) {
  const MotorParams p;
  Motor motor(p);
  motor.setSpeedRadS(0.5 * p.maxSpeedRadS());
  motor.setCommand(0.06);  // the daemon's idle_throttle
  for (int i = 0; i < 50; ++i) {
    run(motor, 0.1);
    ASSERT_FALSE(motor.stopped());
  }
  EXPECT_NEAR(motor.speedRadS(), 0.06 * p.maxSpeedRadS(), 1e-6);
  EXPECT_GT(motor.speedRpm(), 5.0 * p.stop_speed_rpm);
}

TEST(Motor, HoverCommandGivesWeightOverFourOfThrust) {
  const MotorParams p;
  const double command = hoverCommand(p, 0.536, 9.80665, 15.0);
  Motor motor(p);
  motor.setCommand(command);
  motor.setSpeedRadS(motor.targetSpeedRadS(15.0));
  EXPECT_NEAR(4.0 * motor.thrustN(), 0.536 * 9.80665, 1e-9);
}

TEST(Battery, RestingVoltageFollowsTheChargeCurve) {
  BatteryParams p;
  EXPECT_NEAR(openCircuitVoltage(p, 1.0), 16.8, 1e-12);
  EXPECT_NEAR(openCircuitVoltage(p, 0.5), 15.2, 1e-12);
  EXPECT_NEAR(openCircuitVoltage(p, 0.0), 13.2, 1e-12);
  EXPECT_LT(openCircuitVoltage(p, 0.3), openCircuitVoltage(p, 0.4));
}

TEST(Battery, OneMotorAtFullDrawsAbout35AmperesAt16Volts) {
  BatteryParams p;
  p.internal_resistance_ohm = 0.0;
  p.idle_current_a = 0.0;
  p.initial_soc = 0.84;  // 4.00 V per cell
  Battery battery(p);
  battery.updateLoad({1.0, 0.0, 0.0, 0.0});
  EXPECT_NEAR(battery.voltageV(), 16.0, 1e-9);
  EXPECT_NEAR(battery.currentA(), 35.0, 0.5);
}

TEST(Battery, SagsUnderLoadAndDischarges) {
  QuadrotorParams p;
  p.gravity_enabled = false;
  p.contact_enabled = false;
  p.motors_enabled = false;  // the motors spin and draw, but push nothing
  Quadrotor quad(p);
  const double rest_v = quad.batteryVoltageV();
  quad.setMotorSpeedsRadS({1, 1, 1, 1});
  quad.setMotorCommands({0.06, 0.06, 0.06, 0.06});
  quad.advance(0.3);
  const double idle_v = quad.batteryVoltageV();
  const double idle_a = quad.batteryCurrentA();
  const double soc_idle = quad.batterySoc();
  quad.setMotorCommands({1, 1, 1, 1});
  quad.advance(0.3);
  const double full_v = quad.batteryVoltageV();
  const double full_a = quad.batteryCurrentA();
  EXPECT_LT(idle_v, rest_v);
  EXPECT_LT(full_v, idle_v - 1.0);  // four rotors at full: about 100 A through 20 mOhm
  EXPECT_GT(full_a, 60.0);
  EXPECT_LT(idle_a, 2.0);
  EXPECT_LT(quad.batterySoc(), soc_idle);
  EXPECT_LT(soc_idle, 1.0);
  // V = E - I R holds.
  EXPECT_NEAR(
      full_v,
      openCircuitVoltage(p.battery, quad.batterySoc()) - full_a * p.battery.internal_resistance_ohm,
      1e-9);
  // The sag lowers the reachable speed: below command 1 x w_max x E / V_nominal.
  EXPECT_LT(quad.motor(0).speedRadS(), p.motor.maxSpeedRadS() *
                                           openCircuitVoltage(p.battery, quad.batterySoc()) /
                                           p.motor.nominal_voltage_v);
}

}  // namespace
}  // namespace qrecover::plant
