// AttitudeEstimator against synthetic samples of known motion: convergence, bias, the
// accelerometer gate, the collision flag, the boost, yaw, coning, eq. 11, clipping, time faults,
// normalisation and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "estimation/AttitudeEstimator.hpp"
#include "tests/estimation/SyntheticImu.hpp"

namespace qrecover::estimation::test {
namespace {

constexpr std::int64_t kPeriod1kHz_ns = 1'000'000;

/// Drives an estimator with samples of a body at a fixed attitude (or a given motion).
struct Rig {
  explicit Rig(const AttitudeEstimatorConfig& config = {}, double accel_noise = kAccelNoise_m_s2,
               double gyro_noise = kGyroNoise_rad_s, std::uint64_t seed = 7)
      : estimator(config), imu(seed, accel_noise, gyro_noise) {}

  /// `seconds` of samples at `period_ns` with the body held at q_true (rate zero, or the given
  /// gyro reading error), the IMU accelerating by accel_world.
  const AttitudeEstimate& hold(double seconds, const Eigen::Quaterniond& q_true,
                               const Eigen::Vector3d& accel_world = Eigen::Vector3d::Zero(),
                               bool flagged = false,
                               const Eigen::Vector3d& gyro_error = Eigen::Vector3d::Zero(),
                               std::int64_t period_ns = kPeriod1kHz_ns) {
    const auto n =
        static_cast<std::int64_t>(std::llround(seconds * 1e9 / static_cast<double>(period_ns)));
    for (std::int64_t i = 0; i < n; ++i) {
      t_ns += period_ns;
      estimator.update(imu.sample(t_ns, q_true, gyro_error, accel_world), flagged);
    }
    return estimator.estimate();
  }

  AttitudeEstimator estimator;
  SyntheticImu imu;
  std::int64_t t_ns = 0;
};

TEST(AttitudeEstimator, InitialisesRollAndPitchFromTheAccelerometer) {
  Rig rig;
  const Eigen::Quaterniond truth = fromEulerDeg(10.0, -20.0, 0.0);
  rig.hold(0.009, truth);  // nine samples: one short of init_samples
  EXPECT_FALSE(rig.estimator.estimate().initialised);
  rig.hold(0.001, truth);
  ASSERT_TRUE(rig.estimator.estimate().initialised);
  // Ten samples of 0.05 m/s^2 noise: about 0.1 deg.
  EXPECT_LT(angleDeg(rig.estimator.estimate().q_world_from_body, truth), 0.3);
}

TEST(AttitudeEstimator, LevelAttitudeFromSpecificForceHandlesUpsideDown) {
  const Eigen::Quaterniond truth = fromEulerDeg(170.0, 30.0, 0.0);
  const Eigen::Vector3d f = truth.conjugate() * -kGravityWorld;
  EXPECT_LT(angleDeg(levelAttitudeFromSpecificForce(f), truth), 1e-9);
}

TEST(AttitudeEstimator, ConvergesFromATwentyDegreeTiltErrorWithinFourSeconds) {
  Rig rig;
  const Eigen::Quaterniond truth = fromEulerDeg(0.0, 0.0, 30.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  rig.estimator.reset(Eigen::Quaterniond(Eigen::AngleAxisd(20.0 * kDeg, axis)) * truth);
  const double start = tiltErrorDeg(rig.estimator.estimate().q_world_from_body, truth);
  EXPECT_NEAR(start, 20.0, 1e-9);
  // kp = 1: exp(-t) from 20 deg reaches 0.5 deg at 3.7 s (the bias integrator, taking in the
  // last 2.9 deg of the transient, speeds that up and then leaves a 0.2 deg tail).
  rig.hold(3.0, truth);
  EXPECT_GT(tiltErrorDeg(rig.estimator.estimate().q_world_from_body, truth), 0.5);
  rig.hold(1.0, truth);
  EXPECT_LT(tiltErrorDeg(rig.estimator.estimate().q_world_from_body, truth), 0.5);
  // And stays there.
  double worst = 0.0;
  for (int i = 0; i < 50; ++i) {
    rig.hold(0.1, truth);
    worst = std::max(worst, tiltErrorDeg(rig.estimator.estimate().q_world_from_body, truth));
  }
  EXPECT_LT(worst, 0.5);
}

TEST(AttitudeEstimator, ConvergesFromAnUpsideDownEstimate) {
  // 180 deg: the Mahony error |f x v| = sin(angle) is zero there; the filter must not stall.
  for (const double error_deg : {180.0, 150.0}) {
    Rig rig;
    const Eigen::Quaterniond truth = fromEulerDeg(0.0, 0.0, 0.0);
    rig.estimator.reset(fromEulerDeg(error_deg, 0.0, 0.0));
    rig.hold(2.0, truth);
    // Full rate (kp = 1 rad/s) beyond 90 deg: below 90 deg within 1.6 s from 180 deg.
    EXPECT_LT(tiltErrorDeg(rig.estimator.estimate().q_world_from_body, truth), 75.0);
    rig.hold(8.0, truth);
    EXPECT_LT(tiltErrorDeg(rig.estimator.estimate().q_world_from_body, truth), 0.5) << error_deg;
  }
}

TEST(AttitudeEstimator, EstimatesAStaticRollPitchBiasWithinSixtySeconds) {
  Rig rig;
  const Eigen::Vector3d bias = Eigen::Vector3d::Constant(0.5 * kDeg);  // 0.5 deg/s per axis
  rig.imu.gyro_bias = bias;
  const Eigen::Quaterniond truth = fromEulerDeg(0.0, 0.0, 0.0);
  const AttitudeEstimate& e = rig.hold(60.0, truth);
  // Within 0.02 deg/s on the observable axes (horizontal when level).
  EXPECT_NEAR(e.gyro_bias_rad_s.x(), bias.x(), 0.02 * kDeg);
  EXPECT_NEAR(e.gyro_bias_rad_s.y(), bias.y(), 0.02 * kDeg);
  // About the vertical the accelerometer sees nothing: that axis is the calibrator's job.
  EXPECT_NEAR(e.gyro_bias_rad_s.z(), 0.0, 0.02 * kDeg);
  EXPECT_LT(tiltErrorDeg(e.q_world_from_body, truth), 0.1);
  // The rate output is bias-corrected on the observable axes.
  EXPECT_NEAR(rig.hold(0.001, truth).rate_rad_s.head<2>().norm(), 0.0, 0.05);
}

TEST(AttitudeEstimator, BiasStaysWithinItsLimit) {
  AttitudeEstimatorConfig config;
  config.gyro_bias_limit_rad_s = 0.005;
  config.ki = 1.0;
  Rig rig(config);
  rig.imu.gyro_bias = Eigen::Vector3d(0.05, -0.05, 0.0);
  const AttitudeEstimate& e = rig.hold(20.0, Eigen::Quaterniond::Identity());
  EXPECT_NEAR(e.gyro_bias_rad_s.x(), 0.005, 1e-12);
  EXPECT_NEAR(e.gyro_bias_rad_s.y(), -0.005, 1e-12);
}

TEST(AttitudeEstimator, SustainedOneAndAHalfGLeavesTheAttitudeToTheGyro) {
  const Eigen::Quaterniond truth = fromEulerDeg(0.0, 0.0, 0.0);
  // A horizontal acceleration that makes |f| = 1.5 g: g sqrt(1.5^2 - 1) north.
  const Eigen::Vector3d accel(kGravity_m_s2 * std::sqrt(1.25), 0.0, 0.0);
  for (const bool gate_open : {false, true}) {
    AttitudeEstimatorConfig config;
    if (gate_open) {
      config.accel_gate_g = 1.0;  // the control: without the gate the tilt is dragged away
    }
    Rig rig(config);
    rig.hold(1.0, truth);
    const Eigen::Quaterniond before = rig.estimator.estimate().q_world_from_body;
    const std::uint64_t rejected_before = rig.estimator.estimate().accel_rejected_samples;
    bool any_fused = false;
    for (int i = 0; i < 2000; ++i) {
      any_fused |= rig.hold(0.001, truth, accel).accel_fused;
    }
    const AttitudeEstimate& e = rig.estimator.estimate();
    if (gate_open) {
      EXPECT_GT(angleDeg(e.q_world_from_body, before), 10.0);
    } else {
      EXPECT_FALSE(any_fused);
      EXPECT_EQ(e.accel_rejected_samples - rejected_before, 2000U);
      // Pure gyro integration of 0.005 rad/s noise over 2 s: a few thousandths of a degree.
      EXPECT_LT(angleDeg(e.q_world_from_body, before), 0.05);
    }
  }
}

TEST(AttitudeEstimator, CollisionFlagLeavesTheAttitudeToTheGyro) {
  const Eigen::Quaterniond truth = Eigen::Quaterniond::Identity();
  for (const bool flagged : {true, false}) {
    Rig rig;
    rig.estimator.reset(fromEulerDeg(10.0, 0.0, 0.0));
    const AttitudeEstimate& e = rig.hold(1.0, truth, Eigen::Vector3d::Zero(), flagged);
    if (flagged) {
      EXPECT_NEAR(tiltErrorDeg(e.q_world_from_body, truth), 10.0, 0.05);
      EXPECT_FALSE(e.accel_fused);
      EXPECT_EQ(e.accel_rejected_samples, 1000U);
    } else {
      EXPECT_LT(tiltErrorDeg(e.q_world_from_body, truth), 5.0);  // the control: it corrects
    }
  }
}

// After a hit the vehicle tumbles with its motors still at 1 g: the accelerometer reads the
// thrust, (0, 0, -g) in body axes whatever the attitude, and the magnitude gate passes it. The
// rate gate keeps that out: the estimate is the gyro's, exact; without the gate it is dragged
// toward "level" by the whole tilt.
TEST(AttitudeEstimator, ATumbleAtOneGOfThrustLeavesTheAttitudeToTheGyro) {
  const Eigen::Vector3d rate(2.0, 0.5, 0.0);  // [rad/s], a post-impact roll (plant: ~2.2 rad/s)
  for (const bool gated : {true, false}) {
    AttitudeEstimatorConfig config;
    if (!gated) {
      config.accel_max_rate_rad_s = 100.0;
    }
    AttitudeEstimator estimator(config);
    estimator.reset(Eigen::Quaterniond::Identity());
    Eigen::Quaterniond truth = Eigen::Quaterniond::Identity();
    const Eigen::Quaterniond step(Eigen::AngleAxisd(rate.norm() * 1e-3, rate.normalized()));
    double worst = 0.0;
    for (int i = 0; i <= 1000; ++i) {  // 1 s: more than 115 deg of roll
      ImuSample sample;
      sample.time_ns = 1'000'000'000 + i * kPeriod1kHz_ns;
      sample.accel_m_s2 = Eigen::Vector3d(0.0, 0.0, -kGravity_m_s2);  // thrust only
      sample.gyro_rad_s = rate;
      estimator.update(sample, false);
      worst = std::max(worst, tiltErrorDeg(estimator.estimate().q_world_from_body, truth));
      truth = (truth * step).normalized();
    }
    if (gated) {
      EXPECT_LT(worst, 0.2);
      EXPECT_EQ(estimator.estimate().accel_rejected_samples, 1001U);
    } else {
      EXPECT_GT(worst, 10.0);  // the control: the thrust reading pulls the estimate
    }
  }
}

TEST(AttitudeEstimator, BoostReconvergesAFifteenDegreeErrorWithinHalfASecond) {
  const Eigen::Quaterniond truth = Eigen::Quaterniond::Identity();
  for (const bool boost : {true, false}) {
    AttitudeEstimatorConfig config;
    if (!boost) {
      config.boost_kp = config.kp;  // the control: the plain gain is far too slow
    }
    Rig rig(config);
    rig.hold(2.0, truth);
    // An impact: 0.3 s with the collision flagged while the gyro reads 50 deg/s the body never
    // turned (as a clipped or saturated gyro would), leaving a 15 deg tilt error.
    rig.hold(0.3, truth, Eigen::Vector3d::Zero(), true, Eigen::Vector3d(50.0 * kDeg, 0.0, 0.0));
    EXPECT_NEAR(tiltErrorDeg(rig.estimator.estimate().q_world_from_body, truth), 15.0, 0.1);
    const Eigen::Vector3d bias_before = rig.estimator.estimate().gyro_bias_rad_s;
    const AttitudeEstimate& first = rig.hold(0.001, truth);
    EXPECT_TRUE(first.accel_fused);
    EXPECT_TRUE(first.boosted);
    rig.hold(0.498, truth);
    if (boost) {
      EXPECT_TRUE(rig.estimator.estimate().boosted);
      // Frozen while boosted: bit for bit.
      EXPECT_EQ(rig.estimator.estimate().gyro_bias_rad_s, bias_before);
    }
    const double after = tiltErrorDeg(rig.hold(0.001, truth).q_world_from_body, truth);
    if (boost) {
      EXPECT_LT(after, 0.5);
      EXPECT_FALSE(rig.hold(0.001, truth).boosted);  // the boost ends after boost_duration_s
    } else {
      EXPECT_GT(after, 5.0);
    }
  }
}

TEST(AttitudeEstimator, AccelerometerCorrectionNeverTurnsYaw) {
  // A tilt error about a diagonal axis at yaw 60 deg: corrected, yaw kept.
  {
    Rig rig;
    const Eigen::Quaterniond truth = fromEulerDeg(0.0, 0.0, 60.0);
    const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -2.0, 0.0).normalized();
    rig.estimator.reset(Eigen::Quaterniond(Eigen::AngleAxisd(20.0 * kDeg, axis)) * truth);
    const AttitudeEstimate& e = rig.hold(10.0, truth);
    // The tail of the transient that the bias integrator took in below 2.9 deg: 0.2 deg.
    EXPECT_LT(tiltErrorDeg(e.q_world_from_body, truth), 0.3);
    EXPECT_NEAR(yawDeg(e.q_world_from_body), 60.0, 0.1);
  }
  // A pure yaw error: invisible to the accelerometer, left alone.
  {
    Rig rig;
    rig.estimator.reset(fromEulerDeg(0.0, 0.0, 60.0));
    const AttitudeEstimate& e = rig.hold(10.0, fromEulerDeg(0.0, 0.0, 0.0));
    EXPECT_NEAR(yawDeg(e.q_world_from_body), 60.0, 0.1);
  }
}

/// A constant 720 deg/s about a tilted body axis for 1 s, at rest in position (the IMU reads the
/// turning gravity): the estimate must end within 0.5 deg of the exact attitude.
double coningErrorDeg(std::int64_t period_ns, double kp, double rate_deg_s = 720.0,
                      double gyro_noise_rad_s = kGyroNoise_rad_s) {
  AttitudeEstimatorConfig config;
  config.kp = kp;
  config.boost_kp = kp;
  if (kp == 0.0) {
    config.ki = 0.0;  // pure integration
  }
  AttitudeEstimator estimator(config);
  const Eigen::Quaterniond q0 = fromEulerDeg(20.0, -10.0, 0.0);
  estimator.reset(q0);
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 2.0, 3.0).normalized();
  const Eigen::Vector3d rate = rate_deg_s * kDeg * axis;
  SyntheticImu imu(3, kAccelNoise_m_s2, gyro_noise_rad_s);
  const std::int64_t steps = 1'000'000'000 / period_ns;
  Eigen::Quaterniond truth = q0;
  for (std::int64_t k = 0; k <= steps; ++k) {
    const double t_s = static_cast<double>(k * period_ns) * 1e-9;
    truth = q0 * Eigen::Quaterniond(Eigen::AngleAxisd(rate.norm() * t_s, axis));
    estimator.update(imu.sample(k * period_ns, truth, rate), false);
  }
  return angleDeg(estimator.estimate().q_world_from_body, truth);
}

TEST(AttitudeEstimator, ConingAt720DegPerSecondIntegratesExactlyAt1kHz) {
  EXPECT_LT(coningErrorDeg(1'000'000, 0.0), 0.5);
  EXPECT_LT(coningErrorDeg(1'000'000, 1.0), 0.5);
}

TEST(AttitudeEstimator, ConingAt720DegPerSecondIntegratesExactlyAt8kHz) {
  EXPECT_LT(coningErrorDeg(125'000, 0.0), 0.5);
  EXPECT_LT(coningErrorDeg(125'000, 1.0), 0.5);
}

TEST(AttitudeEstimator, BothBranchesOfTheStepAgreeAcrossTheSeriesLimit) {
  // The step uses a series below a half-angle of 0.02 rad (2290 deg/s at 1 kHz) and sin/cos
  // above: noise-free, rates either side of it integrate exactly.
  EXPECT_LT(coningErrorDeg(1'000'000, 0.0, 2200.0, 0.0), 1e-6);
  EXPECT_LT(coningErrorDeg(1'000'000, 0.0, 2400.0, 0.0), 1e-6);
  EXPECT_LT(coningErrorDeg(1'000'000, 0.0, 4000.0, 0.0), 1e-6);
}

TEST(AttitudeEstimator, WorldAccelerationIsZeroAtRest) {
  Rig rig;
  const Eigen::Quaterniond truth = fromEulerDeg(20.0, 10.0, 45.0);
  const AttitudeEstimate& e = rig.hold(2.0, truth);
  // Noise 0.05 m/s^2 per axis plus the tilt error times g.
  EXPECT_LT(e.accel_world_m_s2.norm(), 0.3);
}

TEST(AttitudeEstimator, WorldAccelerationEqualsAKnownHorizontalAcceleration) {
  Rig rig(AttitudeEstimatorConfig{}, 0.0, 0.0);  // noise-free: exact figures
  const Eigen::Quaterniond truth = fromEulerDeg(0.0, 0.0, 30.0);
  // Yaw is unobservable here: give it (initialising from the accelerometer would say yaw 0 and
  // turn the horizontal acceleration by 30 deg).
  rig.estimator.reset(truth);
  rig.hold(1.0, truth);
  // A step inside the gate: the first sample sees it (its own correction tilts q by kp dt
  // times the 11 deg apparent tilt, 0.2 mrad: 2 mm/s^2).
  const Eigen::Vector3d small(2.0, 1.0, 0.0);
  EXPECT_LT((rig.hold(0.001, truth, small).accel_world_m_s2 - small).norm(), 0.01);
  // A collision-sized one outside the gate, held for 1 s: the attitude is the gyro's.
  rig.hold(2.0, truth);
  const Eigen::Vector3d large(12.0, -5.0, 0.0);
  for (int i = 0; i < 1000; ++i) {
    const AttitudeEstimate& e = rig.hold(0.001, truth, large);
    ASSERT_LT((e.accel_world_m_s2 - large).norm(), 0.005) << "sample " << i;
    ASSERT_FALSE(e.accel_fused);
  }
}

TEST(AttitudeEstimator, ReportsAndCountsClipping) {
  Rig rig;
  const Eigen::Quaterniond truth = Eigen::Quaterniond::Identity();
  rig.hold(0.1, truth);
  std::uint64_t accel_clips = 0;
  std::uint64_t gyro_clips = 0;
  for (int i = 0; i < 100; ++i) {
    rig.t_ns += kPeriod1kHz_ns;
    ImuSample s = rig.imu.sample(rig.t_ns, truth, Eigen::Vector3d::Zero());
    s.accel_clipped = i % 10 == 3;
    s.gyro_clipped = i % 7 == 5;
    accel_clips += s.accel_clipped ? 1U : 0U;
    gyro_clips += s.gyro_clipped ? 1U : 0U;
    const AttitudeEstimate& e = rig.estimator.update(s, false);
    EXPECT_EQ(e.accel_clipped, s.accel_clipped);
    EXPECT_EQ(e.gyro_clipped, s.gyro_clipped);
    // A clipped accelerometer is never fused, though it reads 1 g here.
    if (s.accel_clipped) {
      EXPECT_FALSE(e.accel_fused);
    }
    // A clipped gyro arms the boost: this very sample, if its accelerometer is fused.
    if (s.gyro_clipped && !s.accel_clipped) {
      EXPECT_TRUE(e.boosted);
    }
  }
  EXPECT_EQ(rig.estimator.estimate().accel_clipped_samples, accel_clips);
  EXPECT_EQ(rig.estimator.estimate().gyro_clipped_samples, gyro_clips);
  EXPECT_EQ(rig.estimator.estimate().accel_rejected_samples, accel_clips);
  EXPECT_EQ(rig.estimator.estimate().samples, 200U);
}

TEST(AttitudeEstimator, QuaternionStaysNormalisedOverAMillionSamples) {
  AttitudeEstimator estimator;
  estimator.reset(Eigen::Quaterniond::Identity());
  SyntheticImu imu(11, 2.0, 0.5);
  double worst = 0.0;
  for (std::int64_t k = 0; k < 1'000'000; ++k) {
    const double t = static_cast<double>(k) * 1e-3;
    // Large, changing rates and a tumbling "truth" the accelerometer does not match.
    const Eigen::Vector3d rate(5.0 * std::sin(t), 3.0 * std::cos(0.7 * t), 8.0 * std::sin(0.3 * t));
    const AttitudeEstimate& e =
        estimator.update(imu.sample(k * 1'000'000, Eigen::Quaterniond::Identity(), rate), false);
    worst = std::max(worst, std::abs(e.q_world_from_body.norm() - 1.0));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_EQ(estimator.estimate().samples, 1'000'000U);
}

TEST(AttitudeEstimator, RepeatedOutOfOrderAndLateSamplesStayFinite) {
  AttitudeEstimatorConfig config;
  config.accel_max_rate_rad_s = 2.0;  // the 1 rad/s below is not a tumble here
  AttitudeEstimator estimator(config);
  estimator.reset(Eigen::Quaterniond::Identity());
  SyntheticImu imu;
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d rate(1.0, 0.0, 0.0);                        // 1 rad/s about x
  estimator.update(imu.sample(1'000'000'000, level, rate), false);  // the time reference
  estimator.update(imu.sample(1'001'000'000, level, rate), false);  // one 1 ms step
  const Eigen::Quaterniond after_step = estimator.estimate().q_world_from_body;
  EXPECT_NEAR(angleDeg(after_step, level), 0.001 / kDeg, 1e-3);

  // dt = 0 and dt < 0: not integrated, counted, time reference kept.
  estimator.update(imu.sample(1'001'000'000, level, rate), false);
  estimator.update(imu.sample(900'000'000, level, rate), false);
  EXPECT_EQ(estimator.estimate().time_faults, 2U);
  EXPECT_EQ(estimator.estimate().time_ns, 1'001'000'000);
  EXPECT_TRUE(estimator.estimate().q_world_from_body.coeffs().allFinite());
  EXPECT_EQ(estimator.estimate().q_world_from_body.coeffs(), after_step.coeffs());

  // A non-finite gyro is not integrated either.
  ImuSample bad = imu.sample(1'002'000'000, level, rate);
  bad.gyro_rad_s.x() = std::nan("");
  estimator.update(bad, false);
  EXPECT_EQ(estimator.estimate().time_faults, 3U);
  EXPECT_TRUE(estimator.estimate().q_world_from_body.coeffs().allFinite());

  // A 1 s gap: integrated as max_dt_s (20 ms at 1 rad/s, not 1 rad), counted, boost armed.
  const AttitudeEstimate& e = estimator.update(imu.sample(2'001'000'000, level, rate), false);
  EXPECT_EQ(e.time_gaps, 1U);
  EXPECT_TRUE(e.boosted);
  EXPECT_TRUE(e.q_world_from_body.coeffs().allFinite());
  EXPECT_NEAR(angleDeg(e.q_world_from_body, after_step), config.max_dt_s / kDeg, 0.05);
  EXPECT_NEAR(e.q_world_from_body.norm(), 1.0, 1e-12);
}

TEST(AttitudeEstimator, ResetSeedsAttitudeAndClampedBiasAndKeepsCounts) {
  Rig rig;
  rig.hold(0.1, Eigen::Quaterniond::Identity());
  const Eigen::Quaterniond seed = fromEulerDeg(5.0, -3.0, 0.0);
  rig.estimator.reset(Eigen::Quaterniond(seed.coeffs() * 2.0), Eigen::Vector3d(0.01, 0.0, 9.0));
  const AttitudeEstimate& e = rig.estimator.estimate();
  EXPECT_NEAR(e.q_world_from_body.norm(), 1.0, 1e-15);
  EXPECT_LT(angleDeg(e.q_world_from_body, seed), 1e-9);
  EXPECT_EQ(e.gyro_bias_rad_s,
            Eigen::Vector3d(0.01, 0.0, rig.estimator.config().gyro_bias_limit_rad_s));
  EXPECT_EQ(e.samples, 100U);
}

TEST(AttitudeEstimator, TwoRunsAreBitIdentical) {
  auto run = [] {
    Rig rig(AttitudeEstimatorConfig{}, kAccelNoise_m_s2, kGyroNoise_rad_s, 42);
    rig.imu.gyro_bias = Eigen::Vector3d(0.01, -0.005, 0.002);
    rig.hold(2.0, fromEulerDeg(5.0, 2.0, 0.0));
    rig.hold(0.2, fromEulerDeg(5.0, 2.0, 0.0), Eigen::Vector3d(15.0, 0.0, 0.0), true);
    rig.hold(2.0, fromEulerDeg(5.0, 2.0, 0.0));
    return rig.estimator.estimate();
  };
  const AttitudeEstimate a = run();
  const AttitudeEstimate b = run();
  EXPECT_EQ(std::memcmp(a.q_world_from_body.coeffs().data(), b.q_world_from_body.coeffs().data(),
                        4 * sizeof(double)),
            0);
  EXPECT_EQ(std::memcmp(a.gyro_bias_rad_s.data(), b.gyro_bias_rad_s.data(), 3 * sizeof(double)), 0);
  EXPECT_EQ(std::memcmp(a.accel_world_m_s2.data(), b.accel_world_m_s2.data(), 3 * sizeof(double)),
            0);
  EXPECT_EQ(a.samples, b.samples);
  EXPECT_EQ(a.accel_rejected_samples, b.accel_rejected_samples);
}

}  // namespace
}  // namespace qrecover::estimation::test
