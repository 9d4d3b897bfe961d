// The imperfect vehicle in the plant: a weak motor, an off-centre CG and bumper rings away from
// the rotor plane each give the torque the geometry predicts (sign and size, on a simple case).
#include <gtest/gtest.h>

#include <cmath>

#include "tools/plant/Quadrotor.hpp"

namespace qrecover::plant {
namespace {

// Gravity, drag and contact off: only the motors act.
QuadrotorParams motorsOnly() {
  QuadrotorParams p;
  p.gravity_enabled = false;
  p.drag_enabled = false;
  p.contact_enabled = false;
  return p;
}

// The body torque of a quadrotor whose four rotors spin at `speed` [N m].
Eigen::Vector3d torqueAt(const QuadrotorParams& p, double speed) {
  Quadrotor quad(p);
  quad.setState(RigidBodyState{});
  quad.setMotorSpeedsRadS({speed, speed, speed, speed});
  return p.mass.inertia_kg_m2 * quad.acceleration().angular_accel_body_rad_s2;
}

TEST(WeakMotor, LosesItsShareOfThrustAndYawTorque) {
  QuadrotorParams p = motorsOnly();
  const double speed = 0.5 * p.motor.maxSpeedRadS();
  const double thrust = p.motor.thrustCoefficient() * speed * speed;  // each, nominal
  EXPECT_LT(torqueAt(p, speed).norm(), 1e-12) << "four equal rotors: no torque";
  // Motor 1, front right (+a, +a), CCW, at 80 %: 0.2 T missing there. r x (0, 0, -T) =
  // (-r_y T, r_x T, 0), so the deficit gives +0.2 a T in roll (right side down), -0.2 a T in pitch
  // (nose down) and, CCW rotors yawing the body by +c_q T, -0.2 c_q T in yaw.
  p.motor_thrust_scale = {0.8, 1.0, 1.0, 1.0};
  const double a = p.motor.arm_length_m / std::sqrt(2.0);
  const Eigen::Vector3d tau = torqueAt(p, speed);
  EXPECT_NEAR(tau.x(), 0.2 * a * thrust, 1e-9);
  EXPECT_NEAR(tau.y(), -0.2 * a * thrust, 1e-9);
  EXPECT_NEAR(tau.z(), -0.2 * p.motor.yaw_moment_coefficient_m * thrust, 1e-9);
  Quadrotor quad(p);
  quad.setMotorSpeedsRadS({speed, speed, speed, speed});
  EXPECT_NEAR(quad.motor(0).thrustN(), 0.8 * thrust, 1e-9);
  EXPECT_NEAR(quad.motor(1).thrustN(), thrust, 1e-9);
  // The speed the ESC reports is a healthy rotor's.
  EXPECT_EQ(quad.motorSpeedsRadS()[0], quad.motorSpeedsRadS()[1]);
}

TEST(WeakMotor, AThrustLossLaterActsFromThen) {
  QuadrotorParams p = motorsOnly();
  Quadrotor quad(p);
  const double speed = 0.5 * p.motor.maxSpeedRadS();
  quad.setMotorSpeedsRadS({speed, speed, speed, speed});
  const double before = quad.acceleration().accel_world_m_s2.z();
  quad.setMotorThrustScale(2, 0.0);  // motor 3's prop gone
  const double after = quad.acceleration().accel_world_m_s2.z();
  EXPECT_NEAR(after / before, 0.75, 1e-12);
  EXPECT_LT(quad.acceleration().angular_accel_body_rad_s2.x(), 0.0)
      << "motor 3 is front left: the left side drops";
}

TEST(CgOffset, EqualThrustsPitchTheVehicleTowardTheHeavySide) {
  QuadrotorParams p = motorsOnly();
  p.cg_offset_body_m = {0.01, 0.0, 0.0};  // 1 cm forward
  const double speed = 0.5 * p.motor.maxSpeedRadS();
  const double thrust = p.motor.thrustCoefficient() * speed * speed;
  // Every rotor's arm is r - cg: sum of (r_x - 0.01) T = -0.04 T about y: nose down.
  const Eigen::Vector3d tau = torqueAt(p, speed);
  EXPECT_NEAR(tau.y(), -4.0 * 0.01 * thrust, 1e-9);
  EXPECT_NEAR(tau.x(), 0.0, 1e-9);
  p.cg_offset_body_m = {0.0, -0.01, 0.0};  // 1 cm left: the left side drops (negative roll)
  EXPECT_NEAR(torqueAt(p, speed).x(), -4.0 * 0.01 * thrust, 1e-9);
}

// Level, yaw 0, at rest, the front rings (motors 1 and 3) pressed 1 mm into a wall ahead: each
// pushes k d back (no approach speed: no damping; no sliding: no friction). With z the rings'
// FRD z from the CG, tau = r x F has tau_y = z F_x, F_x = -2 k d: tau_y = -2 k d z. A hit below
// the CG (z > 0) pitches the nose down (the bottom is stopped, the top goes on), above it up.
double pitchTorqueOfAFrontHit(const QuadrotorParams& p) {
  const double a = p.motor.arm_length_m / std::sqrt(2.0);
  const double front = a + p.contact.ring_radius_m - p.cg_offset_body_m.x();
  Scene scene;
  scene.planes.push_back(Scene::wall({front - 0.001, 0.0, 0.0}, {-1.0, 0.0, 0.0}));
  Quadrotor quad(p, scene);
  quad.setState(RigidBodyState{});
  const Acceleration acc = quad.acceleration();
  EXPECT_NEAR(acc.accel_world_m_s2.x() * p.mass.mass_kg, -2.0 * p.contact.stiffness * 0.001, 1e-6);
  return (p.mass.inertia_kg_m2 * acc.angular_accel_body_rad_s2).y();
}

TEST(HitHeight, TheRingsHeightAboveOrBelowTheCgSetsTheContactTorque) {
  QuadrotorParams p;
  p.gravity_enabled = false;
  p.motors_enabled = false;
  p.drag_enabled = false;
  const double force = 2.0 * p.contact.stiffness * 0.001;
  // Default: the rings in the rotor plane, 2 cm above the CG: nose up.
  EXPECT_NEAR(pitchTorqueOfAFrontHit(p), force * 0.02, 1e-9);
  // The rings hung 4 cm below the CG: nose down, twice as hard.
  p.contact.ring_z_m = 0.04;
  EXPECT_NEAR(pitchTorqueOfAFrontHit(p), -force * 0.04, 1e-9);
  // The same lever arm from a CG 4 cm above the frame's centre with the rings at its height.
  p.contact.ring_z_m = 0.0;
  p.cg_offset_body_m = {0.0, 0.0, -0.04};
  EXPECT_NEAR(pitchTorqueOfAFrontHit(p), -force * 0.04, 1e-9);
  // At the CG's height: no torque at all.
  p.cg_offset_body_m = Eigen::Vector3d::Zero();
  p.contact.ring_z_m = 0.0;
  EXPECT_NEAR(pitchTorqueOfAFrontHit(p), 0.0, 1e-9);
}

}  // namespace
}  // namespace qrecover::plant
