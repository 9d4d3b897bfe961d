// The draws: reproducible per run index alone, inside their documented ranges, and turned into
// the scenario the sample says.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "tools/montecarlo/Envelope.hpp"

namespace qrecover::montecarlo {
namespace {

TEST(Envelope, RunIsReproducibleAloneAndStreamsDiffer) {
  const EnvelopeSample a = drawSample(7, Stream::kCollision, 123);
  const EnvelopeSample b = drawSample(7, Stream::kCollision, 123);
  EXPECT_EQ(a.speed_m_s, b.speed_m_s);
  EXPECT_EQ(a.imu_seed, b.imu_seed);
  EXPECT_EQ(a.friction, b.friction);
  EXPECT_NE(drawSample(7, Stream::kCollision, 124).speed_m_s, a.speed_m_s);
  EXPECT_NE(drawSample(8, Stream::kCollision, 123).speed_m_s, a.speed_m_s);
  EXPECT_NE(drawSample(7, Stream::kFreeAir, 123).speed_m_s, a.speed_m_s);
}

TEST(Envelope, DrawsStayInTheirRangesAndCoverThem) {
  double min_speed = 10.0;
  double max_speed = 0.0;
  double max_incidence = 0.0;
  int negative_incidence = 0;
  double min_scale = 1.0;
  double min_mass = 2.0;
  double max_mass = 0.0;
  double min_height = 1.0;
  double max_height = -1.0;
  double max_cg = 0.0;
  int below = 0;
  std::array<int, 4> weak{};
  for (std::uint64_t i = 0; i < 2000; ++i) {
    const EnvelopeSample s = drawSample(1, Stream::kCollision, i);
    ASSERT_GE(s.speed_m_s, 0.5);
    ASSERT_LT(s.speed_m_s, 4.0);
    ASSERT_GE(s.weak_motor, 1);
    ASSERT_LE(s.weak_motor, 4);
    ASSERT_GE(s.weak_motor_scale, 0.75);
    ASSERT_LE(s.weak_motor_scale, 1.0);
    ASSERT_GE(s.mass_scale, 0.85);
    ASSERT_LE(s.mass_scale, 1.15);
    for (double offset : s.cg_offset_m) {
      ASSERT_LE(std::abs(offset), 0.01);
      max_cg = std::max(max_cg, std::abs(offset));
    }
    ASSERT_GE(s.hit_height_m, -0.05);
    ASSERT_LE(s.hit_height_m, 0.10);
    ++weak[static_cast<std::size_t>(s.weak_motor - 1)];
    min_scale = std::min(min_scale, s.weak_motor_scale);
    min_mass = std::min(min_mass, s.mass_scale);
    max_mass = std::max(max_mass, s.mass_scale);
    min_height = std::min(min_height, s.hit_height_m);
    max_height = std::max(max_height, s.hit_height_m);
    below += s.hit_height_m < 0.0 ? 1 : 0;
    ASSERT_LE(std::abs(s.incidence_deg), 45.0);
    ASSERT_GE(s.rotor_plane_z_m, -0.06);
    ASSERT_LE(s.rotor_plane_z_m, -0.02);
    ASSERT_GE(s.yaw_deg, 45.0);
    ASSERT_LE(s.yaw_deg, 135.0);
    ASSERT_GE(s.lead_s, 0.05);
    ASSERT_LE(s.lead_s, 0.2);
    ASSERT_GE(s.stiffness_n_m, 1.2e4);
    ASSERT_LE(s.stiffness_n_m, 4.8e4);
    ASSERT_GE(s.restitution, 0.3);
    ASSERT_LE(s.restitution, 0.7);
    ASSERT_GE(s.friction, 0.05);
    ASSERT_LE(s.friction, 0.3);
    for (double scale : s.inertia_scale) {
      ASSERT_GE(scale, 0.85);
      ASSERT_LE(scale, 1.15);
    }
    ASSERT_GE(s.tau_up_scale, 0.7);
    ASSERT_LE(s.tau_down_scale, 1.3);
    ASSERT_LE(std::abs(s.imu_odr_error_ppm), 1000.0);
    ASSERT_EQ(s.roll_deg, 0.0) << "collision runs start level";
    min_speed = std::min(min_speed, s.speed_m_s);
    max_speed = std::max(max_speed, s.speed_m_s);
    max_incidence = std::max(max_incidence, std::abs(s.incidence_deg));
    negative_incidence += s.incidence_deg < 0.0 ? 1 : 0;
  }
  EXPECT_LT(min_speed, 0.52);
  EXPECT_GT(max_speed, 3.98);
  EXPECT_GT(max_incidence, 44.0);
  EXPECT_GT(negative_incidence, 800);
  EXPECT_LT(negative_incidence, 1200);
  EXPECT_LT(min_scale, 0.76);
  EXPECT_LT(min_mass, 0.86);
  EXPECT_GT(max_mass, 1.14);
  EXPECT_LT(min_height, -0.049);
  EXPECT_GT(max_height, 0.099);
  EXPECT_GT(max_cg, 0.0099);
  EXPECT_GT(below, 2000 / 3 - 100) << "a third of the hits below the CG";
  EXPECT_LT(below, 2000 / 3 + 100);
  for (int n : weak) {
    EXPECT_GT(n, 400) << "every motor is the weak one about a quarter of the time";
  }
}

TEST(Envelope, TheNominalRangesKeepTheOtherDrawsAndZeroTheVehicleErrors) {
  for (std::uint64_t i = 0; i < 200; ++i) {
    const EnvelopeSample imperfect = drawSample(1, Stream::kCollision, i);
    const EnvelopeSample nominal =
        drawSample(1, Stream::kCollision, i, EnvelopeRanges::nominalVehicle());
    ASSERT_GE(nominal.speed_m_s, 0.5);
    ASSERT_LT(nominal.speed_m_s, 3.0);
    // The same engine position for every other quantity.
    EXPECT_EQ(nominal.yaw_deg, imperfect.yaw_deg);
    EXPECT_EQ(nominal.friction, imperfect.friction);
    EXPECT_EQ(nominal.imu_seed, imperfect.imu_seed);
    EXPECT_EQ(nominal.weak_motor, imperfect.weak_motor);
    EXPECT_EQ(nominal.weak_motor_scale, 1.0);
    EXPECT_EQ(nominal.mass_scale, 1.0);
    EXPECT_EQ(nominal.cg_offset_m[0], 0.0);
    EXPECT_EQ(nominal.hit_height_m, -nominal.rotor_plane_z_m) << "the rings in the rotor plane";
    const plant::Scenario s = collisionScenario(nominal);
    EXPECT_EQ(s.physics.mass.mass_kg, plant::QuadrotorParams{}.mass.mass_kg);
    EXPECT_EQ(*s.physics.contact.ring_z_m, s.physics.motor.rotor_plane_z_m);
  }
}

TEST(Envelope, EveryOtherFreeAirRunIsAggressive) {
  const EnvelopeSample gentle = drawSample(1, Stream::kFreeAir, 4);
  EXPECT_EQ(gentle.roll_deg, 0.0);
  EXPECT_EQ(gentle.rate_deg_s[0], 0.0);
  double max_rate = 0.0;
  for (std::uint64_t i = 1; i < 200; i += 2) {
    const EnvelopeSample s = drawSample(1, Stream::kFreeAir, i);
    ASSERT_LE(std::abs(s.roll_deg), 60.0);
    ASSERT_LE(std::abs(s.pitch_deg), 60.0);
    for (double rate : s.rate_deg_s) {
      ASSERT_LE(std::abs(rate), 720.0);
      max_rate = std::max(max_rate, std::abs(rate));
    }
  }
  EXPECT_GT(max_rate, 700.0);
}

TEST(Envelope, ScenariosCarryTheSample) {
  EnvelopeSample s;
  s.speed_m_s = 2.0;
  s.incidence_deg = -30.0;
  s.lead_s = 0.1;
  s.yaw_deg = 60.0;
  s.stiffness_n_m = 3e4;
  s.restitution = 0.4;
  s.friction = 0.2;
  s.rotor_plane_z_m = -0.05;
  s.inertia_scale = {0.9, 1.1, 1.0};
  s.tau_up_scale = 1.2;
  s.imu_odr_error_ppm = 500.0;
  s.weak_motor = 2;
  s.weak_motor_scale = 0.8;
  s.mass_scale = 1.1;
  s.cg_offset_m = {0.005, -0.004, 0.01};
  s.hit_height_m = -0.03;
  const plant::Scenario wall = collisionScenario(s);
  ASSERT_EQ(wall.walls.size(), 1U);
  EXPECT_EQ(wall.walls[0].normal, Eigen::Vector3d(-1.0, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(wall.walls[0].point_m.x(), 1.0);
  EXPECT_TRUE(wall.ground);
  EXPECT_NEAR(wall.velocity_m_s.x(), 2.0 * std::cos(30.0 * plant::kDegToRad), 1e-12);
  EXPECT_NEAR(wall.velocity_m_s.y(), -2.0 * std::sin(30.0 * plant::kDegToRad), 1e-12);
  EXPECT_NEAR(wall.impact_gap_m, wall.velocity_m_s.x() * 0.1, 1e-12);
  EXPECT_NEAR(wall.attitude_rad.z(), 60.0 * plant::kDegToRad, 1e-12);
  EXPECT_EQ(wall.physics.contact.stiffness, 3e4);
  EXPECT_EQ(wall.physics.contact.restitution, 0.4);
  EXPECT_EQ(wall.physics.contact.friction, 0.2);
  EXPECT_EQ(wall.physics.motor.rotor_plane_z_m, -0.05);
  EXPECT_NEAR(wall.physics.mass.inertia_kg_m2(0, 0), 0.9 * 2.4e-3, 1e-12);
  EXPECT_NEAR(wall.physics.mass.inertia_kg_m2(1, 1), 1.1 * 2.4e-3, 1e-12);
  EXPECT_NEAR(wall.physics.motor.time_constant_up_s, 1.2 * 0.0125, 1e-12);
  EXPECT_EQ(wall.imu_odr_error_ppm, 500.0);
  EXPECT_EQ(wall.physics.motor_thrust_scale[1], 0.8);
  EXPECT_EQ(wall.physics.motor_thrust_scale[0], 1.0);
  EXPECT_NEAR(wall.physics.mass.mass_kg, 1.1 * 0.536, 1e-12);
  EXPECT_EQ(wall.physics.cg_offset_body_m, Eigen::Vector3d(0.005, -0.004, 0.01));
  // 3 cm below the true CG, which is 1 cm below the frame's centre: the rings at z = +4 cm.
  EXPECT_NEAR(*wall.physics.contact.ring_z_m, 0.04, 1e-12);
  const plant::Scenario air = freeAirScenario(s);
  EXPECT_TRUE(air.walls.empty());
  EXPECT_FALSE(air.ground);
  EXPECT_EQ(air.velocity_m_s, wall.velocity_m_s);
  EXPECT_EQ(air.physics.motor_thrust_scale[1], 0.8) << "free air flies the same vehicle";
}

}  // namespace
}  // namespace qrecover::montecarlo
