// Rigid-body dynamics of the plant: free fall, hover equilibrium, and the conservation laws of a
// torque-free tumbling body under RK4 with quaternion renormalisation.
#include <gtest/gtest.h>

#include <cmath>

#include "tools/plant/Quadrotor.hpp"

namespace qrecover::plant {
namespace {

QuadrotorParams bareParams() {
  QuadrotorParams p;
  p.motors_enabled = false;
  p.contact_enabled = false;
  p.drag_enabled = false;
  return p;
}

TEST(RigidBody, FreeFallFollowsHalfGTSquared) {
  Quadrotor quad(bareParams());
  RigidBodyState s;
  s.position_m = {1.0, -2.0, -100.0};
  quad.setState(s);
  const double g = quad.params().gravity_m_s2;
  for (int step = 1; step <= 300; ++step) {
    quad.advance(0.01);
    const double t = 0.01 * step;
    const double expected_drop = 0.5 * g * t * t;
    const double drop = quad.state().position_m.z() - (-100.0);
    ASSERT_NEAR(drop, expected_drop, 1e-6 * expected_drop) << "t = " << t;
    ASSERT_NEAR(quad.state().velocity_m_s.z(), g * t, 1e-9 * g * t);
  }
  EXPECT_DOUBLE_EQ(quad.state().position_m.x(), 1.0);
  EXPECT_DOUBLE_EQ(quad.state().position_m.y(), -2.0);
}

TEST(RigidBody, HoverCommandHoldsTheVehicleStill) {
  QuadrotorParams p;
  p.contact_enabled = false;
  Quadrotor quad(p);
  RigidBodyState s;
  s.position_m = {0.0, 0.0, -2.0};
  quad.setState(s);
  // Steady hover speed: total thrust m g; then the command that holds it at this voltage.
  const double speed =
      std::sqrt(p.mass.mass_kg * p.gravity_m_s2 / 4.0 / p.motor.thrustCoefficient());
  quad.setMotorSpeedsRadS({speed, speed, speed, speed});
  const double command = quad.hoverCommand();
  EXPECT_DOUBLE_EQ(command, hoverCommand(p, quad.batteryVoltageV()));
  EXPECT_GT(command, 0.2);
  EXPECT_LT(command, 0.35);  // about 28 % of full speed = 7.8 % of full thrust
  quad.setMotorCommands({command, command, command, command});
  for (int i = 0; i < 2000; ++i) {
    quad.advance(1e-3);
    // Bounds: only the battery's slow discharge (about 0.1 % SoC in 2 s) lowers the thrust, by
    // well under 1e-3 of the weight: < 1 cm/s after 2 s. Symmetric motors: no torque at all.
    ASSERT_LT(quad.state().velocity_m_s.norm(), 0.01);
    ASSERT_LT(quad.state().rate_rad_s.norm(), 1e-9);
  }
  EXPECT_NEAR(quad.state().position_m.z(), -2.0, 0.01);
}

TEST(RigidBody, TorqueFreeTumblingConservesEnergyAndMomentum) {
  QuadrotorParams p = bareParams();
  p.gravity_enabled = false;
  Eigen::Matrix3d inertia;
  inertia << 3.0e-3, 1.0e-4, -5.0e-5,  //
      1.0e-4, 4.0e-3, 2.0e-4,          //
      -5.0e-5, 2.0e-4, 6.0e-3;
  p.mass.inertia_kg_m2 = inertia;
  Quadrotor quad(p);
  RigidBodyState s;
  s.rate_rad_s = {10.0, -7.0, 5.0};
  s.q_world_from_body =
      Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()));
  quad.setState(s);
  const double energy0 = rotationalEnergy(p.mass, s);
  const Eigen::Vector3d momentum0 = angularMomentumWorld(p.mass, s);
  for (int i = 0; i < 10'000; ++i) {
    quad.advance(1e-3);
  }
  const RigidBodyState& end = quad.state();
  EXPECT_LT(std::abs(rotationalEnergy(p.mass, end) / energy0 - 1.0), 1e-6);
  EXPECT_LT(std::abs(angularMomentumWorld(p.mass, end).norm() / momentum0.norm() - 1.0), 1e-6);
  EXPECT_LT((angularMomentumWorld(p.mass, end) - momentum0).norm() / momentum0.norm(), 1e-6);
  EXPECT_LT(std::abs(end.q_world_from_body.norm() - 1.0), 1e-12);
  // It did tumble (the rates changed direction in the body).
  EXPECT_GT((end.rate_rad_s - s.rate_rad_s).norm(), 1.0);
}

}  // namespace
}  // namespace qrecover::plant
