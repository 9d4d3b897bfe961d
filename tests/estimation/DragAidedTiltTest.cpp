// The attitude estimator's drag model (RotorDragObserver) against synthetic flights whose specific
// force is exactly what thrust and drag make: a pitch that holds a sustained horizontal
// acceleration reads as level to the direction of f, and stays true with the drag model; yaw is
// never touched; on the ground the correction is Mahony's; a wrong drag coefficient leaves the
// error eps a / g the observer's analysis predicts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "estimation/AttitudeEstimator.hpp"
#include "tests/estimation/SyntheticImu.hpp"

namespace qrecover::estimation::test {
namespace {

constexpr std::int64_t kPeriodNs = 1'000'000;
constexpr double kMass_kg = 0.536;
constexpr double kDragPerS = 0.233;
constexpr double kQuadraticPerM = 0.019;

AttitudeEstimatorConfig withDrag(double drag_per_s = kDragPerS,
                                 double quadratic_per_m = kQuadraticPerM) {
  AttitudeEstimatorConfig c;
  c.kp = 1.0;
  c.ki = 0.05;
  c.accel_max_rate_rad_s = 60.0 * kDeg;
  c.drag.drag_per_s = drag_per_s;
  c.drag.quadratic_drag_per_m = quadratic_per_m;
  return c;
}

struct Outcome {
  double max_tilt_error_deg = 0.0;
  double max_yaw_error_deg = 0.0;
  double final_speed_error_m_s = 0.0;
  double true_speed_m_s = 0.0;
  std::uint64_t boosted_samples = 0;
};

/// `hover_s` level in still air, then a pitch that makes `accel` north at every instant for
/// `accel_s` (tan(pitch) = -(a + d v) / g with the true drag d = mu + c |v|), heading `yaw_deg`.
/// The estimator is told the thrust that flies it; from `flagged_from_s` for `flagged_s` every
/// sample comes with a collision flag (a hit's rejection, the motion unchanged).
Outcome fly(const AttitudeEstimatorConfig& config, double accel_m_s2, double true_mu, double true_c,
            double accel_noise = kAccelNoise_m_s2, double yaw_deg = 0.0, double hover_s = 2.0,
            double accel_s = 3.0, double flagged_from_s = -1.0, double flagged_s = 0.0) {
  AttitudeEstimator estimator(config);
  SyntheticImu imu(11, accel_noise, kGyroNoise_rad_s);
  const Eigen::Quaterniond heading(Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()));
  estimator.reset(heading);
  Outcome out;
  double speed = 0.0;  // along the heading
  double pitch = 0.0;
  const auto n = static_cast<std::int64_t>((hover_s + accel_s) * 1e9 / kPeriodNs);
  const double dt = static_cast<double>(kPeriodNs) * 1e-9;
  for (std::int64_t i = 0; i <= n; ++i) {
    const double t = static_cast<double>(i) * dt;
    const double a = t > hover_s ? accel_m_s2 : 0.0;
    const double d = true_mu + true_c * std::abs(speed);
    const double next_pitch = -std::atan((a + d * speed) / kGravity_m_s2);
    const double pitch_rate = (next_pitch - pitch) / dt;
    pitch = next_pitch;
    const Eigen::Quaterniond q =
        heading * Eigen::Quaterniond(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()));
    const Eigen::Vector3d accel_world = heading * Eigen::Vector3d(a, 0.0, 0.0);
    const double thrust_per_kg =
        (kGravity_m_s2 + d * std::cos(pitch) * speed * std::sin(pitch)) / std::cos(pitch);
    estimator.setExpectedThrust(thrust_per_kg * kMass_kg);
    const bool flagged = t >= flagged_from_s && t < flagged_from_s + flagged_s;
    const AttitudeEstimate& e = estimator.update(
        imu.sample(i * kPeriodNs, q, Eigen::Vector3d(0.0, pitch_rate, 0.0), accel_world), flagged);
    out.boosted_samples += e.boosted ? 1U : 0U;
    out.max_tilt_error_deg = std::max(out.max_tilt_error_deg, tiltErrorDeg(e.q_world_from_body, q));
    out.max_yaw_error_deg =
        std::max(out.max_yaw_error_deg, std::abs(yawDeg(e.q_world_from_body) - yaw_deg));
    const Eigen::Vector3d velocity_world = heading * Eigen::Vector3d(speed, 0.0, 0.0);
    out.final_speed_error_m_s = (e.velocity_world_m_s.head<2>() - velocity_world.head<2>()).norm();
    speed += a * dt;
  }
  out.true_speed_m_s = speed;
  return out;
}

TEST(DragAidedTilt, MahonyReadsASustainedAccelerationAsLevel) {
  AttitudeEstimatorConfig mahony = withDrag(0.0, 0.0);
  const Outcome o = fly(mahony, 0.3 * kGravity_m_s2, kDragPerS, kQuadraticPerM);
  std::printf("Mahony, 0.3 g for 3 s: tilt error max %.2f deg\n", o.max_tilt_error_deg);
  EXPECT_GT(o.max_tilt_error_deg, 10.0);
}

TEST(DragAidedTilt, StaysWithinTwoDegreesThroughThreeSecondsAtPointThreeG) {
  const Outcome o = fly(withDrag(), 0.3 * kGravity_m_s2, kDragPerS, kQuadraticPerM);
  std::printf("drag model, 0.3 g for 3 s: tilt error max %.2f deg, speed %.1f m/s (error %.2f)\n",
              o.max_tilt_error_deg, o.true_speed_m_s, o.final_speed_error_m_s);
  EXPECT_LT(o.max_tilt_error_deg, 2.0);
  EXPECT_NEAR(o.true_speed_m_s, 8.8, 0.1);
  EXPECT_LT(o.final_speed_error_m_s, 0.5);  // the body velocity is what the drag measures
}

TEST(DragAidedTilt, NeverTurnsTheHeading) {
  const Outcome o =
      fly(withDrag(), 0.3 * kGravity_m_s2, kDragPerS, kQuadraticPerM, kAccelNoise_m_s2, 60.0);
  EXPECT_LT(o.max_tilt_error_deg, 2.0);
  EXPECT_LT(o.max_yaw_error_deg, 0.05);  // gyro noise alone: the correction is tilt only
}

TEST(DragAidedTilt, AWrongDragCoefficientLeavesAboutEpsTimesTheAcceleration) {
  for (const double eps : {-0.3, 0.3}) {
    const Outcome o = fly(withDrag(kDragPerS * (1.0 + eps), kQuadraticPerM * (1.0 + eps)),
                          0.3 * kGravity_m_s2, kDragPerS, kQuadraticPerM);
    std::printf("drag model %+.0f %%, 0.3 g for 3 s: tilt error max %.2f deg\n", eps * 100.0,
                o.max_tilt_error_deg);
    // |eps| a / g = 0.09 rad = 5.2 deg in the steady state, below Mahony's 17 deg.
    EXPECT_LT(o.max_tilt_error_deg, 7.0);
  }
}

// A hit's rejection in flight ends without Mahony's boost: the gyro carried the attitude through
// it, and the direction of f, the thrust axis, reads level while the vehicle leans and
// accelerates. Boosted, the estimate would level onto it in some 0.3 s (6 deg off here, and the
// loop would hold the vehicle at that lean: in the Monte Carlo most of the hits that never
// levelled did so).
TEST(DragAidedTilt, AHitsRejectionInFlightIsNotBoostedOntoTheThrustAxis) {
  // 1 m/s^2 forward (a 6 deg lean at the end) with a 0.15 s rejection 1 s into it.
  const Outcome hit =
      fly(withDrag(), 1.0, kDragPerS, kQuadraticPerM, kAccelNoise_m_s2, 0.0, 2.0, 2.0, 3.0, 0.15);
  std::printf("a hit's rejection at 1 m/s^2: tilt error %.2f deg, %llu samples boosted\n",
              hit.max_tilt_error_deg, static_cast<unsigned long long>(hit.boosted_samples));
  EXPECT_EQ(hit.boosted_samples, 0U);
  EXPECT_LT(hit.max_tilt_error_deg, 1.0);
}

TEST(DragAidedTilt, OnTheGroundTheCorrectionIsMahonys) {
  AttitudeEstimator estimator(withDrag());
  SyntheticImu imu(3, kAccelNoise_m_s2, kGyroNoise_rad_s);
  const Eigen::Quaterniond slope = fromEulerDeg(8.0, -5.0, 0.0);
  estimator.reset(Eigen::Quaterniond::Identity());
  estimator.setExpectedThrust(0.0);  // idle: the ground holds the vehicle, tilted
  for (std::int64_t i = 1; i <= 8000; ++i) {
    estimator.update(imu.sample(i * kPeriodNs, slope, Eigen::Vector3d::Zero()), false);
  }
  const AttitudeEstimate& e = estimator.estimate();
  EXPECT_FALSE(e.drag_aided);
  EXPECT_LT(tiltErrorDeg(e.q_world_from_body, slope), 0.5);
  EXPECT_EQ(e.velocity_world_m_s, Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace qrecover::estimation::test
