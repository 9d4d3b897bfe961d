// The bumper contact: the exact Hunt-Crossley damping, restitution of a centred wall hit, and
// the torque of an off-centre one.
#include <gtest/gtest.h>

#include <cmath>

#include "tools/plant/Contact.hpp"
#include "tools/plant/PrescribedMotion.hpp"
#include "tools/plant/Quadrotor.hpp"

namespace qrecover::plant {
namespace {

TEST(HuntCrossley, DampingRatioSatisfiesTheExactRelation) {
  for (double e = 0.1; e < 0.96; e += 0.05) {
    const double u = huntCrossleyDampingRatio(e);
    EXPECT_GT(u, 0.0);
    EXPECT_LT(u, 1.0 / e);
    EXPECT_LT(std::abs(huntCrossleyResidual(u, e)), 1e-9) << "e = " << e;
  }
  // At e = 0.05 the root sits 1.6e-8 below 1/e, where the residual's slope is e / (1 - e u) =
  // 3e6: one ulp of u moves it by 1e-8. There the solution must be the root to a few ulps: the
  // residual changes sign within 4 ulps either side.
  const double e = 0.05;
  const double u = huntCrossleyDampingRatio(e);
  double below = u;
  double above = u;
  for (int i = 0; i < 4; ++i) {
    below = std::nextafter(below, 0.0);
    above = std::nextafter(above, 1.0 / e);
  }
  EXPECT_LT(huntCrossleyResidual(below, e), 0.0);
  EXPECT_GT(huntCrossleyResidual(above, e), 0.0);
  EXPECT_LT(std::abs(huntCrossleyResidual(u, e)), 1e-7);
}

TEST(HuntCrossley, MatchesEquation10NearPerfectRestitution) {
  for (const double e : {0.99, 0.995, 0.999}) {
    const double exact = huntCrossleyDampingRatio(e);
    const double eq10 = huntCrossleyDampingRatioEq10(e);
    // Both are 1.5 (1 - e) to first order; they part at second order in (1 - e).
    EXPECT_NEAR(exact / eq10, 1.0, 2.0 * (1.0 - e)) << "e = " << e;
  }
  // ... and not at e = 0.5, which is why eq. 10 is not used.
  EXPECT_GT(std::abs(huntCrossleyDampingRatio(0.5) / huntCrossleyDampingRatioEq10(0.5) - 1.0), 0.1);
}

TEST(HuntCrossley, ForceIsNeverNegative) {
  const ContactParams p;
  EXPECT_EQ(huntCrossleyForce(p, 100.0, 0.0, 5.0), 0.0);
  EXPECT_EQ(huntCrossleyForce(p, 1e6, 0.001, -1.0), 0.0);
  EXPECT_NEAR(huntCrossleyForce(p, 0.0, 0.002, 0.0), p.stiffness * 0.002, 1e-9);
}

// Motors and gravity off, frictionless: the vehicle flies into a wall ahead.
QuadrotorParams wallParams(double rotor_plane_z_m) {
  QuadrotorParams p;
  p.gravity_enabled = false;
  p.motors_enabled = false;
  p.drag_enabled = false;
  p.contact.friction = 0.0;
  p.motor.rotor_plane_z_m = rotor_plane_z_m;
  return p;
}

struct HitResult {
  Eigen::Vector3d velocity;
  Eigen::Vector3d rate;
  double max_penetration = 0.0;
  double contact_time_s = 0.0;
};

HitResult flyInto(const QuadrotorParams& p, const Plane& wall, const Eigen::Vector3d& velocity,
                  double yaw_rad) {
  Scene scene;
  scene.planes.push_back(wall);
  Quadrotor quad(p, scene);
  RigidBodyState s;
  s.position_m = wall.point_m + 0.2 * wall.normal;  // 0.2 m from the wall, in front of it
  s.velocity_m_s = velocity;
  s.q_world_from_body = quaternionFromEuler(0.0, 0.0, yaw_rad);
  quad.setState(s);
  HitResult r;
  const double duration = 0.25 / velocity.norm() + 0.1;
  for (int i = 0; i < static_cast<int>(duration / 1e-4); ++i) {
    quad.advance(1e-4);
    if (quad.contactActive()) {
      r.contact_time_s += 1e-4;
    }
    r.max_penetration = std::max(r.max_penetration, quad.penetrationM());
  }
  EXPECT_FALSE(quad.contactActive());
  r.velocity = quad.state().velocity_m_s;
  r.rate = quad.state().rate_rad_s;
  return r;
}

class CentredHit : public ::testing::TestWithParam<double> {};

TEST_P(CentredHit, ReboundsAtRestitutionWithoutRotation) {
  const double v = GetParam();
  const QuadrotorParams p = wallParams(0.0);
  const Plane wall = Scene::wall({1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0});
  // Yaw 0: the two front rings (motors 1 and 3) hit together, symmetric about the CG.
  const HitResult r = flyInto(p, wall, {v, 0.0, 0.0}, 0.0);
  EXPECT_NEAR(-r.velocity.x(), p.contact.restitution * v, 0.05 * p.contact.restitution * v);
  EXPECT_NEAR(r.velocity.y(), 0.0, 1e-9);
  EXPECT_NEAR(r.velocity.z(), 0.0, 1e-9);
  EXPECT_LT(r.rate.norm(), 1e-6);
  // Two rings in parallel: k_eff = 2k, duration about pi sqrt(m / 2k) = 10.5 ms (the damped
  // contact ends a bit earlier).
  EXPECT_GT(r.contact_time_s, 0.006);
  EXPECT_LT(r.contact_time_s, 0.015);
  EXPECT_GT(r.max_penetration, 0.0);
  // Yaw -45 deg: motor 1's ring alone leads, on the line through the CG.
  const HitResult single = flyInto(p, wall, {v, 0.0, 0.0}, -std::atan(1.0));
  EXPECT_NEAR(-single.velocity.x(), p.contact.restitution * v, 0.05 * p.contact.restitution * v);
  EXPECT_LT(single.rate.norm(), 1e-6);
}

INSTANTIATE_TEST_SUITE_P(PaperSpeeds, CentredHit, ::testing::Values(0.5, 2.0));

TEST(OffCentreHit, RollsAsTheLeverArmPredicts) {
  // Flying east (+y) into a wall facing west, level, yaw 0: the right rings (motors 1 and 4) hit
  // in the rotor plane, 2 cm ABOVE the CG (r_z = -0.02 in FRD). The wall pushes west:
  // F = (0, -F, 0), body = world axes. tau = r x F has
  //   tau_x = r_y F_z - r_z F_y = 0 - (-0.02)(-F) = -0.02 F < 0,
  // the y torques of the two rings (r_x = +-0.078) cancel in tau_z = r_x F_y - r_y F_x. So the
  // roll rate turns negative (left side down: the top is stopped while the CG goes on) and the
  // pitch and yaw rates stay zero.
  const QuadrotorParams p = wallParams(-0.02);
  const Plane wall = Scene::wall({0.0, 1.0, 0.0}, {0.0, -1.0, 0.0});
  const HitResult r = flyInto(p, wall, {0.0, 2.0, 0.0}, 0.0);
  EXPECT_LT(r.rate.x(), -1.0);
  EXPECT_LT(std::abs(r.rate.y()), 1e-6);
  EXPECT_LT(std::abs(r.rate.z()), 1e-6);
  EXPECT_LT(r.velocity.y(), 0.0);  // rebound
  // A rotor plane below the CG rolls the other way.
  const HitResult below = flyInto(wallParams(+0.02), wall, {0.0, 2.0, 0.0}, 0.0);
  EXPECT_GT(below.rate.x(), 1.0);
}

// What the IMU reads through a hit with the wall's friction: the friction's linear zone (below
// slip_speed_m_s) is stiff against the sub-step, so the derivative at one instant swings with it,
// while the body's velocity barely changes. The mean acceleration over each advance is the
// velocity's change, and integrates to it exactly; the instantaneous one does not.
TEST(FrictionHit, TheMeanAccelerationIntegratesToTheVelocityThroughTheHit) {
  QuadrotorParams p = wallParams(0.0);
  p.contact.friction = 0.3;
  const Plane wall = Scene::wall({1.0, 0.0, 0.0}, {-1.0, 0.0, 0.0});
  Scene scene;
  scene.planes.push_back(wall);
  Quadrotor quad(p, scene);
  RigidBodyState s;
  s.position_m = wall.point_m + 0.2 * wall.normal;
  s.velocity_m_s = {2.0, 0.0, 0.0};
  s.rate_rad_s = {0.0, 0.0, 0.1};  // the ring's contact point slides a little along the wall
  s.q_world_from_body = quaternionFromEuler(0.0, 0.0, std::atan(1.0) * 2.0);
  quad.setState(s);
  Eigen::Vector3d mean_sum = Eigen::Vector3d::Zero();
  Eigen::Vector3d instant_sum = Eigen::Vector3d::Zero();
  bool touched = false;
  for (int i = 0; i < 200; ++i) {  // 1 ms a sample, as the IMU model samples at 1 kHz
    quad.advance(1e-3);
    touched = touched || quad.contactActive();
    mean_sum += quad.meanAcceleration().accel_world_m_s2 * 1e-3;
    instant_sum += quad.acceleration().accel_world_m_s2 * 1e-3;
  }
  ASSERT_TRUE(touched);
  const Eigen::Vector3d change = quad.state().velocity_m_s - s.velocity_m_s;
  EXPECT_LT((mean_sum - change).norm(), 1e-9);
  EXPECT_GT((instant_sum - change).norm(), 0.05) << "the friction is no longer stiff: "
                                                 << "the mean is still right, this test is not";
}

}  // namespace
}  // namespace qrecover::plant
