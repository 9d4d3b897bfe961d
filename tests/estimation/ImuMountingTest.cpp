// ImuMounting: mounting rotations, offset and scale, and the lever arm to the centre of mass.
#include <gtest/gtest.h>

#include "estimation/AttitudeEstimator.hpp"
#include "estimation/ImuMounting.hpp"

namespace qrecover::estimation {
namespace {

constexpr double kTol = 1e-12;

bool near(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return (a - b).norm() < kTol;
}

TEST(ImuMounting, IdentityByDefault) {
  const ImuMounting mounting;
  const ImuSample s = mounting.toBodySample(42, Eigen::Vector3d(1.0, 2.0, 3.0),
                                            Eigen::Vector3d(-1.0, 0.5, 0.25), true, false);
  EXPECT_EQ(s.time_ns, 42);
  EXPECT_TRUE(near(s.accel_m_s2, Eigen::Vector3d(1.0, 2.0, 3.0)));
  EXPECT_TRUE(near(s.gyro_rad_s, Eigen::Vector3d(-1.0, 0.5, 0.25)));
  EXPECT_TRUE(s.accel_clipped);
  EXPECT_FALSE(s.gyro_clipped);
}

TEST(ImuMounting, YawedNinetyDegreesMapsSensorXToBodyY) {
  ImuMountingConfig config;
  config.yaw_deg = 90.0;
  const ImuMounting mounting(config);
  // The sensor's x axis lies along body y: a roll rate (body x) reads on sensor -y.
  const ImuSample s = mounting.toBodySample(0, Eigen::Vector3d(1.0, 0.0, -kGravity_m_s2),
                                            Eigen::Vector3d(0.0, -1.0, 0.0), false, true);
  EXPECT_TRUE(near(s.accel_m_s2, Eigen::Vector3d(0.0, 1.0, -kGravity_m_s2)));
  EXPECT_TRUE(near(s.gyro_rad_s, Eigen::Vector3d(1.0, 0.0, 0.0)));
  EXPECT_TRUE(s.gyro_clipped);
}

TEST(ImuMounting, UpsideDownMapsSensorZToBodyMinusZ) {
  ImuMountingConfig config;
  config.roll_deg = 180.0;
  const ImuMounting mounting(config);
  // Level at rest, an upside-down sensor reads +g on its z axis; the body must read -g.
  const ImuSample s = mounting.toBodySample(0, Eigen::Vector3d(0.5, 0.25, kGravity_m_s2),
                                            Eigen::Vector3d(0.1, 0.2, 0.3), false, false);
  EXPECT_TRUE(near(s.accel_m_s2, Eigen::Vector3d(0.5, -0.25, -kGravity_m_s2)));
  EXPECT_TRUE(near(s.gyro_rad_s, Eigen::Vector3d(0.1, -0.2, -0.3)));
}

TEST(ImuMounting, RotationIsYawPitchRollInThatOrder) {
  // Pitch 90 deg: sensor x points up (body -z).
  EXPECT_TRUE(near(rotationFromRollPitchYawDeg(0.0, 90.0, 0.0) * Eigen::Vector3d::UnitX(),
                   -Eigen::Vector3d::UnitZ()));
  // Roll 90 then yaw 90: sensor y -> (roll) body z -> (yaw about z) still body z.
  EXPECT_TRUE(near(rotationFromRollPitchYawDeg(90.0, 0.0, 90.0) * Eigen::Vector3d::UnitY(),
                   Eigen::Vector3d::UnitZ()));
  // ... and sensor z -> (roll) body -y -> (yaw) body x.
  EXPECT_TRUE(near(rotationFromRollPitchYawDeg(90.0, 0.0, 90.0) * Eigen::Vector3d::UnitZ(),
                   Eigen::Vector3d::UnitX()));
}

TEST(ImuMounting, OffsetAndScaleApplyInSensorAxesBeforeTheRotation) {
  ImuMountingConfig config;
  config.yaw_deg = 90.0;
  config.accel_offset_m_s2 = Eigen::Vector3d(0.1, 0.1, 0.2);
  config.accel_scale = Eigen::Vector3d(1.0, 2.0, 1.1);
  const ImuMounting mounting(config);
  // f_cal = scale .* (raw - offset) = (1.0, -2.0, -9.9), then sensor x -> body y, y -> body -x.
  const ImuSample s = mounting.toBodySample(0, Eigen::Vector3d(1.1, -0.9, -8.8),
                                            Eigen::Vector3d::Zero(), false, false);
  EXPECT_TRUE(near(s.accel_m_s2, Eigen::Vector3d(2.0, 1.0, -9.9)));
  EXPECT_TRUE(near(mounting.accelOffset(), config.accel_offset_m_s2));
  EXPECT_TRUE(near(mounting.accelScale(), config.accel_scale));
}

TEST(ImuMounting, LeverArmRemovesCentripetalAndTangentialTerms) {
  // Spinning at 10 rad/s about body z and speeding up at 5 rad/s^2, hovering; the IMU 0.1 m
  // forward of the centre of mass reads -w^2 r = (-10, 0, 0) and alpha x r = (0, 0.5, 0) extra.
  const Eigen::Vector3d f_cg(0.0, 0.0, -kGravity_m_s2);
  const Eigen::Vector3d w(0.0, 0.0, 10.0);
  const Eigen::Vector3d alpha(0.0, 0.0, 5.0);
  const Eigen::Vector3d r(0.1, 0.0, 0.0);
  const Eigen::Vector3d f_imu = f_cg + Eigen::Vector3d(-10.0, 0.5, 0.0);
  EXPECT_TRUE(near(specificForceAtCentreOfMass(f_imu, w, alpha, r), f_cg));
  // At the centre of mass itself nothing changes.
  EXPECT_TRUE(near(specificForceAtCentreOfMass(f_imu, w, alpha, Eigen::Vector3d::Zero()), f_imu));
}

}  // namespace
}  // namespace qrecover::estimation
