// GyroBiasCalibrator at rest with noise, under motion, and as the seed of the estimator.
#include <gtest/gtest.h>

#include <cstdint>

#include "estimation/AttitudeEstimator.hpp"
#include "estimation/GyroBiasCalibrator.hpp"
#include "tests/estimation/SyntheticImu.hpp"

namespace qrecover::estimation::test {
namespace {

constexpr std::int64_t kPeriod_ns = 1'000'000;

struct CalibrationRig {
  CalibrationRig() : imu(5, kAccelNoise_m_s2, kGyroNoise_rad_s) {
    imu.gyro_bias = Eigen::Vector3d(0.01, -0.02, 0.005);
  }
  /// `n` samples at 1 kHz of the body at q turning at `rate`.
  void feed(std::int64_t n, const Eigen::Quaterniond& q,
            const Eigen::Vector3d& rate = Eigen::Vector3d::Zero(),
            const Eigen::Vector3d& accel_world = Eigen::Vector3d::Zero()) {
    for (std::int64_t i = 0; i < n; ++i) {
      t_ns += kPeriod_ns;
      calibrator.addSample(imu.sample(t_ns, q, rate, accel_world));
    }
  }
  GyroBiasCalibrator calibrator;
  SyntheticImu imu;
  std::int64_t t_ns = 0;
};

TEST(GyroBiasCalibrator, RecoversTheBiasAtRestWithNoise) {
  CalibrationRig rig;
  rig.feed(1000, Eigen::Quaterniond::Identity());  // 0.999 s from the first sample
  EXPECT_FALSE(rig.calibrator.done());
  EXPECT_EQ(rig.calibrator.bias(), Eigen::Vector3d::Zero());
  rig.feed(1, Eigen::Quaterniond::Identity());
  ASSERT_TRUE(rig.calibrator.done());
  // 1001 samples of 0.005 rad/s noise: sigma 1.6e-4 rad/s per axis; 5e-4 is 3 sigma.
  EXPECT_LT((rig.calibrator.bias() - rig.imu.gyro_bias).cwiseAbs().maxCoeff(), 5e-4);
  EXPECT_EQ(rig.calibrator.restarts(), 0U);
  EXPECT_EQ(rig.calibrator.samples(), 1001U);
  // Done is final: later samples, even moving ones, change nothing.
  const Eigen::Vector3d bias = rig.calibrator.bias();
  rig.feed(100, Eigen::Quaterniond::Identity(), Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_EQ(rig.calibrator.bias(), bias);
}

TEST(GyroBiasCalibrator, RestartsWhenTheVehicleTurns) {
  CalibrationRig rig;
  rig.feed(500, Eigen::Quaterniond::Identity());
  // Picked up: 0.2 rad/s for 50 ms.
  rig.feed(50, Eigen::Quaterniond::Identity(), Eigen::Vector3d(0.0, 0.2, 0.0));
  EXPECT_GE(rig.calibrator.restarts(), 1U);
  rig.feed(900, Eigen::Quaterniond::Identity());
  EXPECT_FALSE(rig.calibrator.done());  // a fresh second is needed after the motion
  rig.feed(200, Eigen::Quaterniond::Identity());
  ASSERT_TRUE(rig.calibrator.done());
  EXPECT_LT((rig.calibrator.bias() - rig.imu.gyro_bias).cwiseAbs().maxCoeff(), 5e-4);
}

TEST(GyroBiasCalibrator, RestartsOnAccelerationClippingAndTimeGoingBack) {
  CalibrationRig rig;
  rig.feed(300, Eigen::Quaterniond::Identity());
  // A push: 0.2 g sideways for one sample.
  rig.feed(1, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero(),
           Eigen::Vector3d(0.2 * kGravity_m_s2, 0.0, 0.0));
  EXPECT_EQ(rig.calibrator.restarts(), 1U);
  rig.feed(300, Eigen::Quaterniond::Identity());
  // A clipped sample.
  rig.t_ns += kPeriod_ns;
  ImuSample clipped =
      rig.imu.sample(rig.t_ns, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero());
  clipped.gyro_clipped = true;
  rig.calibrator.addSample(clipped);
  EXPECT_EQ(rig.calibrator.restarts(), 2U);
  rig.feed(300, Eigen::Quaterniond::Identity());
  // Time going back restarts; the same time again is ignored.
  const std::uint32_t before = rig.calibrator.samples();
  rig.calibrator.addSample(
      rig.imu.sample(rig.t_ns, Eigen::Quaterniond::Identity(), Eigen::Vector3d::Zero()));
  EXPECT_EQ(rig.calibrator.samples(), before);
  rig.calibrator.addSample(rig.imu.sample(rig.t_ns - 5 * kPeriod_ns, Eigen::Quaterniond::Identity(),
                                          Eigen::Vector3d::Zero()));
  EXPECT_EQ(rig.calibrator.restarts(), 3U);
  EXPECT_EQ(rig.calibrator.samples(), 0U);
  EXPECT_FALSE(rig.calibrator.done());
  rig.calibrator.reset();
  EXPECT_EQ(rig.calibrator.restarts(), 0U);
}

TEST(GyroBiasCalibrator, SeedsTheLevelAttitudeOfTheEstimator) {
  CalibrationRig rig;
  const Eigen::Quaterniond truth = fromEulerDeg(5.0, -3.0, 0.0);
  rig.feed(1001, truth);
  ASSERT_TRUE(rig.calibrator.done());
  // Mean of 1001 samples of 0.05 m/s^2 noise: 1.6e-3 m/s^2, 0.01 deg.
  EXPECT_LT(angleDeg(rig.calibrator.levelAttitude(), truth), 0.05);
  EXPECT_LT((rig.calibrator.meanSpecificForce() - truth.conjugate() * -kGravityWorld).norm(), 0.01);

  // Seeded with it, the estimator starts level and knows the bias about every axis, the
  // vertical included, so a yaw bias no longer drifts the heading.
  AttitudeEstimator estimator;
  estimator.reset(rig.calibrator.levelAttitude(), rig.calibrator.bias());
  for (int i = 0; i < 10'000; ++i) {
    rig.t_ns += kPeriod_ns;
    estimator.update(rig.imu.sample(rig.t_ns, truth, Eigen::Vector3d::Zero()), false);
  }
  EXPECT_LT(angleDeg(estimator.estimate().q_world_from_body, truth), 0.2);
}

}  // namespace
}  // namespace qrecover::estimation::test
