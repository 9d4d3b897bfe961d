// The IMU model, its sample clock and the sampler: truth at rest and under rotation, clipping,
// the ODR error, determinism, and the prescribed hover and tilt sweep against analytic readings.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tools/plant/ImuModel.hpp"
#include "tools/plant/ImuSampler.hpp"
#include "tools/plant/SampleClock.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace qrecover::plant {
namespace {

constexpr double kG = kStandardGravity;
const std::array<double, 4> kStill{0.0, 0.0, 0.0, 0.0};

ImuParams ideal() {
  ImuParams p;
  p.noise_enabled = false;
  p.accel_bias_m_s2.setZero();
  p.gyro_bias_rad_s.setZero();
  p.accel_scale_error.setZero();
  p.gyro_scale_error.setZero();
  p.vibration_accel_m_s2_at_max_speed = 0.0;
  return p;
}

TEST(ImuModel, AtRestLevelReadsMinusGPlusBias) {
  ImuParams p = ideal();
  p.accel_bias_m_s2 = {0.1, -0.2, 0.3};
  p.gyro_bias_rad_s = {0.01, 0.02, -0.03};
  p.accel_scale_error = {0.0, 0.0, 0.01};
  ImuModel imu(p, 1);
  const ImuMeasurement m = imu.measure(5, RigidBodyState{}, Eigen::Vector3d::Zero(),
                                       Eigen::Vector3d::Zero(), kStill, kStill);
  EXPECT_EQ(m.time_ns, 5);
  EXPECT_NEAR((m.accel_m_s2 - Eigen::Vector3d(0.1, -0.2, -1.01 * kG + 0.3)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m.gyro_rad_s - p.gyro_bias_rad_s).norm(), 0.0, 1e-15);
  EXPECT_FALSE(m.accelClipped());
  // Mounted upside down (sensor x forward, z up): the sensor's z reads +g.
  ImuParams flipped = ideal();
  flipped.body_from_sensor = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitX()).toRotationMatrix();
  ImuModel upside_down(flipped, 1);
  const ImuMeasurement f = upside_down.measure(0, RigidBodyState{}, Eigen::Vector3d::Zero(),
                                               Eigen::Vector3d::Zero(), kStill, kStill);
  EXPECT_NEAR((f.accel_m_s2 - Eigen::Vector3d(0.0, 0.0, kG)).norm(), 0.0, 1e-12);
}

TEST(ImuModel, LeverArmAddsCentripetalAndTangentialTerms) {
  ImuParams p = ideal();
  p.lever_arm_body_m = {0.05, 0.0, 0.0};
  ImuModel imu(p, 1);
  RigidBodyState s;
  s.rate_rad_s = {0.0, 0.0, 10.0};
  // w x (w x r) = -|w|^2 r = (-5, 0, 0); alpha x r = (0, 0, 20) x (0.05, 0, 0) = (0, 1, 0).
  const ImuMeasurement m =
      imu.measure(0, s, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 20.0), kStill, kStill);
  EXPECT_NEAR((m.accel_m_s2 - Eigen::Vector3d(-5.0, 1.0, -kG)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((m.gyro_rad_s - s.rate_rad_s).norm(), 0.0, 1e-15);
}

TEST(ImuModel, ClipsAtSixteenGAndTwoThousandDps) {
  ImuModel imu(ideal(), 1);
  RigidBodyState s;
  s.rate_rad_s = {40.0, 30.0, -36.0};  // 2292, 1719, -2063 dps
  // World accel (200, 0, 0) level: specific force x = 200 m/s^2 = 20.4 g.
  const ImuMeasurement m = imu.measure(0, s, Eigen::Vector3d(200.0, -100.0, 0.0),
                                       Eigen::Vector3d::Zero(), kStill, kStill);
  EXPECT_EQ(m.accel_clipped_axes, 0b001);
  EXPECT_NEAR(m.accel_m_s2.x(), 16.0 * kG, 1e-12);
  EXPECT_NEAR(m.accel_m_s2.y(), -100.0, 1e-12);
  EXPECT_EQ(m.gyro_clipped_axes, 0b101);
  EXPECT_NEAR(m.gyro_rad_s.x(), 2000.0 * kDegToRad, 1e-12);
  EXPECT_NEAR(m.gyro_rad_s.z(), -2000.0 * kDegToRad, 1e-12);
  EXPECT_NEAR(m.gyro_rad_s.y(), 30.0, 1e-12);
  EXPECT_TRUE(m.accelClipped());
  EXPECT_TRUE(m.gyroClipped());
}

TEST(ImuModel, IsDeterministicGivenTheSeed) {
  ImuParams p;  // noise on
  ImuModel a(p, 99);
  ImuModel b(p, 99);
  ImuModel c(p, 100);
  bool differs = false;
  for (int i = 0; i < 100; ++i) {
    const auto ma = a.measure(i, RigidBodyState{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                              kStill, kStill);
    const auto mb = b.measure(i, RigidBodyState{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                              kStill, kStill);
    const auto mc = c.measure(i, RigidBodyState{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                              kStill, kStill);
    ASSERT_EQ(ma.accel_m_s2, mb.accel_m_s2);
    ASSERT_EQ(ma.gyro_rad_s, mb.gyro_rad_s);
    differs = differs || ma.accel_m_s2 != mc.accel_m_s2;
  }
  EXPECT_TRUE(differs);
}

TEST(ImuModel, NoiseHasTheDatasheetDensity) {
  ImuParams p = ideal();
  p.noise_enabled = true;
  ImuModel imu(p, 5);
  double sum2 = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const auto m = imu.measure(i, RigidBodyState{}, Eigen::Vector3d::Zero(),
                               Eigen::Vector3d::Zero(), kStill, kStill);
    sum2 += m.gyro_rad_s.squaredNorm();
  }
  const double sigma = std::sqrt(sum2 / (3.0 * n));
  EXPECT_NEAR(sigma, 2.8e-3 * kDegToRad * std::sqrt(500.0), 0.02 * sigma);
}

TEST(ImuModel, VibrationScalesWithSpeedSquared) {
  ImuParams p = ideal();
  p.vibration_accel_m_s2_at_max_speed = 4.0;
  ImuModel imu(p, 1);
  const double w = 0.5 * p.max_speed_rad_s;
  const auto m = imu.measure(0, RigidBodyState{}, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                             {w, 0.0, 0.0, 0.0}, {0.0, 0.0, 0.0, 0.0});
  EXPECT_NEAR(m.accel_m_s2.x(), 1.0, 1e-12);  // 4 m/s^2 x 0.5^2 along the phase-0 direction
}

TEST(SampleClock, OdrErrorGivesTheExpectedSampleCount) {
  for (const auto& [ppm, expected] :
       {std::pair{100.0, 10001}, std::pair{-100.0, 9999}, std::pair{0.0, 10000}}) {
    SampleClock clock(1000.0, ppm, 0);
    int count = 0;
    while (clock.nextSampleTimeNs() <= 10'000'000'000) {
      ++count;
      clock.advance();
    }
    EXPECT_EQ(count, expected) << ppm << " ppm";
  }
  SampleClock fast(8000.0, 0.0, 1000);
  EXPECT_EQ(fast.nextSampleTimeNs(), 1000 + 125'000);
}

TEST(ImuSampler, StopsThePlantExactlyAtEachSample) {
  QuadrotorParams qp;
  qp.motors_enabled = false;
  qp.contact_enabled = false;
  qp.drag_enabled = false;
  Quadrotor quad(qp);
  ImuModel imu(ideal(), 1);
  SampleClock clock(3000.0, 37.0, 1'000'000);  // 333.32 us: off the sub-step grid
  ImuSampler sampler(quad, imu, clock, 1'000'000);
  std::vector<std::int64_t> times;
  std::vector<double> vz;
  for (int cycle = 1; cycle <= 100; ++cycle) {
    sampler.advanceTo(1'000'000 + cycle * 1'000'000, [&](const ImuMeasurement& m) {
      times.push_back(m.time_ns);
      vz.push_back(quad.state().velocity_m_s.z());
      // Free fall: the accelerometer reads zero.
      EXPECT_LT(m.accel_m_s2.norm(), 1e-9);
    });
  }
  EXPECT_EQ(sampler.timeNs(), 101'000'000);
  ASSERT_EQ(times.size(), 300U);
  for (std::size_t i = 0; i < times.size(); ++i) {
    EXPECT_NEAR(vz[i], qp.gravity_m_s2 * static_cast<double>(times[i] - 1'000'000) * 1e-9, 1e-9);
  }
}

TEST(PrescribedHover, ReadsTheTiltedGravity) {
  Scenario s = loadScenario(QRECOVER_SCENARIO_DIR "/hover.toml");
  ASSERT_EQ(s.mode, RunMode::kHover);
  s.imu.noise_enabled = false;
  s.imu.vibration_accel_m_s2_at_max_speed = 0.0;
  ScenarioPlant plant(s, 0);
  const double roll = 3.0 * kDegToRad;
  const Eigen::Vector3d truth(0.0, -kG * std::sin(roll), -kG * std::cos(roll));
  const Eigen::Vector3d expected =
      (Eigen::Vector3d::Ones() + s.imu.accel_scale_error).cwiseProduct(truth) +
      s.imu.accel_bias_m_s2;
  int samples = 0;
  plant.sampler().advanceTo(plant.endNs(), [&](const ImuMeasurement& m) {
    ++samples;
    ASSERT_LT((m.accel_m_s2 - expected).norm(), 1e-9);
    ASSERT_LT((m.gyro_rad_s - s.imu.gyro_bias_rad_s).norm(), 1e-12);
  });
  EXPECT_EQ(samples, 10001);  // 10 s at 1 kHz, +100 ppm
  EXPECT_NEAR(plant.quadrotor().state().position_m.z(), -2.0, 1e-12);
  EXPECT_GT(plant.quadrotor().motorSpeedsRpm()[0], 5000.0);  // the motors run (vibration)
}

TEST(PrescribedHover, NoisyMeanMatchesTheTruth) {
  const Scenario s = loadScenario(QRECOVER_SCENARIO_DIR "/hover.toml");
  ScenarioPlant plant(s, 0);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  plant.sampler().advanceTo(plant.endNs(), [&](const ImuMeasurement& m) {
    sum += m.accel_m_s2;
    ++n;
  });
  const double roll = 3.0 * kDegToRad;
  const Eigen::Vector3d truth(0.0, -kG * std::sin(roll), -kG * std::cos(roll));
  const Eigen::Vector3d expected =
      (Eigen::Vector3d::Ones() + s.imu.accel_scale_error).cwiseProduct(truth) +
      s.imu.accel_bias_m_s2;
  // White noise of 70 ug/sqrt(Hz) x sqrt(500 Hz) = 15 mm/s^2 per sample; vibration averages out
  // over whole rotor turns. 10^4 samples: the mean is good to well under 5 mm/s^2.
  EXPECT_LT((sum / n - expected).norm(), 5e-3);
}

TEST(TiltSweep, ReadsTheAnalyticSpecificForceAndRates) {
  Scenario s = loadScenario(QRECOVER_SCENARIO_DIR "/tilt_sweep.toml");
  ASSERT_EQ(s.mode, RunMode::kTiltSweep);
  s.imu = ideal();
  s.imu.odr_hz = 1000.0;
  ScenarioPlant plant(s, 0);
  TiltSweepMotion motion(s.tilt_sweep);
  const double ar = s.tilt_sweep.roll_amplitude_rad;
  const double ap = s.tilt_sweep.pitch_amplitude_rad;
  const double wr = 2.0 * M_PI * s.tilt_sweep.roll_frequency_hz;
  const double wp = 2.0 * M_PI * s.tilt_sweep.pitch_frequency_hz;
  double max_roll = 0.0;
  plant.sampler().advanceTo(plant.endNs(), [&](const ImuMeasurement& m) {
    const double t = static_cast<double>(m.time_ns) * 1e-9;
    const double phi = ar * std::sin(wr * t);
    const double th = ap * std::sin(wp * t);
    const double phi_d = ar * wr * std::cos(wr * t);
    const double th_d = ap * wp * std::cos(wp * t);
    // Specific force of a body at rest in position: -g in body axes = R^T (0, 0, -g), ZYX.
    const Eigen::Vector3d f(kG * std::sin(th), -kG * std::sin(phi) * std::cos(th),
                            -kG * std::cos(phi) * std::cos(th));
    const Eigen::Vector3d w(phi_d, th_d * std::cos(phi), -th_d * std::sin(phi));
    ASSERT_LT((m.accel_m_s2 - f).norm(), 1e-9) << "t = " << t;
    ASSERT_LT((m.gyro_rad_s - w).norm(), 1e-9) << "t = " << t;  // plant time in double s
    max_roll = std::max(max_roll, std::abs(phi));
    // The body rate is the attitude's derivative: 2 Im(q^-1 dq/dt) by central difference.
    const double h = 1e-6;
    const Eigen::Quaterniond qa = motion.at(t - h).state.q_world_from_body;
    const Eigen::Quaterniond qb = motion.at(t + h).state.q_world_from_body;
    const Eigen::Quaterniond q = motion.at(t).state.q_world_from_body;
    const Eigen::Vector4d dq = (Eigen::Vector4d(qb.w(), qb.x(), qb.y(), qb.z()) -
                                Eigen::Vector4d(qa.w(), qa.x(), qa.y(), qa.z())) /
                               (2.0 * h);
    const Eigen::Quaterniond rate = q.conjugate() * Eigen::Quaterniond(dq[0], dq[1], dq[2], dq[3]);
    ASSERT_LT((2.0 * rate.vec() - w).norm(), 1e-6);
  });
  EXPECT_GT(max_roll, 0.99 * ar);
}

}  // namespace
}  // namespace qrecover::plant
