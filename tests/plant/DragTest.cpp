// Drag of the plant: the rotors' (momentum) drag, F_i = -k_r w_i v_i,perp at each hub, which makes
// the accelerometer read -mu v_body in the rotor plane, and the body's drag.
#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "tools/plant/Drag.hpp"
#include "tools/plant/Quadrotor.hpp"

namespace qrecover::plant {
namespace {

constexpr double kG = 9.80665;

/// The hover speed of each rotor of the default airframe [rad/s].
double hoverSpeedRadS() {
  const QuadrotorParams p;
  return std::sqrt(p.mass.mass_kg * kG / 4.0 / p.motor.thrustCoefficient());
}

std::array<double, 4> allAt(double w) {
  return {w, w, w, w};
}

TEST(RotorDrag, GivesMuOfPointTwoPerSecondAtHover) {
  const QuadrotorParams p;
  const double w = hoverSpeedRadS();
  EXPECT_NEAR(w, 875.0, 1.0);
  RigidBodyState s;
  s.velocity_m_s = {2.0, -1.0, 0.5};  // the vertical part is along the rotor axis: no drag
  const Wrench rotor = rotorDragWrench(p.drag, p.motor, s, allAt(w));
  const double mu = 4.0 * p.drag.rotor_n_per_rad_s_m_s * w / p.mass.mass_kg;
  EXPECT_NEAR(mu, 0.196, 0.002);
  EXPECT_NEAR(rotor.force_world_n.x(), -mu * p.mass.mass_kg * 2.0, 1e-9);
  EXPECT_NEAR(rotor.force_world_n.y(), mu * p.mass.mass_kg * 1.0, 1e-9);
  EXPECT_NEAR(rotor.force_world_n.z(), 0.0, 1e-12);
  // At the hubs, 2 cm above the CG: moving forward pitches the nose up (FRD: +y torque).
  EXPECT_GT(rotor.torque_body_n_m.y(), 0.0);
}

TEST(RotorDrag, ActsInTheRotorPlaneOfATiltedBody) {
  const QuadrotorParams p;
  RigidBodyState s;
  s.q_world_from_body = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitY());
  s.velocity_m_s = {3.0, 0.0, 0.0};
  const Wrench rotor = rotorDragWrench(p.drag, p.motor, s, allAt(hoverSpeedRadS()));
  const Eigen::Vector3d body = s.q_world_from_body.conjugate() * rotor.force_world_n;
  EXPECT_NEAR(body.z(), 0.0, 1e-12);
  const Eigen::Vector3d v_body = s.q_world_from_body.conjugate() * s.velocity_m_s;
  EXPECT_NEAR(body.x(), -4.0 * p.drag.rotor_n_per_rad_s_m_s * hoverSpeedRadS() * v_body.x(), 1e-9);
}

TEST(RotorDrag, ScalesWithRotorSpeedAndVanishesWhenStopped) {
  const QuadrotorParams p;
  RigidBodyState s;
  s.velocity_m_s = {2.0, 0.0, 0.0};
  const double f1 = rotorDragWrench(p.drag, p.motor, s, allAt(800.0)).force_world_n.x();
  const double f2 = rotorDragWrench(p.drag, p.motor, s, allAt(1600.0)).force_world_n.x();
  EXPECT_NEAR(f2, 2.0 * f1, 1e-12);
  EXPECT_EQ(rotorDragWrench(p.drag, p.motor, s, allAt(0.0)).force_world_n, Eigen::Vector3d::Zero());
}

TEST(RotorDrag, DampsAYawSpin) {
  const QuadrotorParams p;
  RigidBodyState s;
  s.rate_rad_s = {0.0, 0.0, 5.0};
  const Wrench rotor = rotorDragWrench(p.drag, p.motor, s, allAt(hoverSpeedRadS()));
  EXPECT_LT(rotor.torque_body_n_m.z(), 0.0);
  EXPECT_NEAR(rotor.force_world_n.norm(), 0.0, 1e-12);  // the four cancel
}

TEST(RotorDrag, TheAccelerometerReadsMinusMuTimesTheBodyVelocity) {
  // Level at hover, flying north at 3 m/s, body drag off: the specific force in the rotor plane
  // is the rotor drag alone, f_x = -mu v_x, which the estimator's drag model expects.
  QuadrotorParams p;
  p.drag.linear_n_per_m_s = 0.0;
  p.drag.quadratic_n_per_m2_s2 = 0.0;
  p.contact_enabled = false;
  Quadrotor quad(p);
  RigidBodyState s;
  s.velocity_m_s = {3.0, 0.0, 0.0};
  quad.setState(s);
  quad.setMotorSpeedsRadS(allAt(hoverSpeedRadS()));
  const Eigen::Vector3d a = quad.acceleration().accel_world_m_s2;
  const Eigen::Vector3d f = a - Eigen::Vector3d(0.0, 0.0, kG);  // level: body = world
  const double mu = 4.0 * p.drag.rotor_n_per_rad_s_m_s * hoverSpeedRadS() / p.mass.mass_kg;
  EXPECT_NEAR(f.x(), -mu * 3.0, 1e-6);
  EXPECT_NEAR(f.y(), 0.0, 1e-9);
}

}  // namespace
}  // namespace qrecover::plant
