// AttitudeController (eq. 13-16, tilt first, sign hysteresis) on the kinematics alone,
// q' = 1/2 q (x) omega_des(q): the PX4-style convergence test, eq. 13's symmetry, the Lyapunov
// function V = 1 - |q_err,0| and the hysteresis against noise near a 180 deg error.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "control/AttitudeController.hpp"
#include "control/AttitudeThrustController.hpp"

namespace qrecover::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The shipped NORMAL profile (tilt and yaw: the PX4 test needs the whole attitude to converge;
// RECOVERY has yaw weight 0 and gets its own Lyapunov test below).
AttitudeController shippedController() {
  const AttitudeThrustConfig config = defaultAttitudeThrustConfig();
  AttitudeController controller;
  controller.setProportionalGain(config.normal.attitude_gain_1_s, config.normal.yaw_weight);
  controller.setRateLimit(config.normal.rate_limit_rad_s);
  controller.setSignHysteresis(config.sign_hysteresis);
  return controller;
}

// Exact step of q' = 1/2 q (x) omega for omega constant over dt.
Eigen::Quaterniond integrate(const Eigen::Quaterniond& q, const Eigen::Vector3d& omega, double dt) {
  const double angle = omega.norm() * dt;
  if (angle == 0.0) {
    return q;
  }
  return (q * Eigen::Quaterniond(Eigen::AngleAxisd(angle, omega.normalized()))).normalized();
}

double errorAngle(const Eigen::Quaterniond& q, const Eigen::Quaterniond& q_des) {
  return 2.0 * std::acos(std::min(1.0, std::abs((q.conjugate() * q_des).w())));
}

Eigen::Quaterniond negated(const Eigen::Quaterniond& q) {
  return Eigen::Quaterniond(-q.w(), -q.x(), -q.y(), -q.z());
}

Eigen::Quaterniond randomAttitude(std::mt19937_64& rng) {
  // Uniform on SO(3): a normalised 4-D Gaussian.
  std::normal_distribution<double> n(0.0, 1.0);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

std::vector<Eigen::Quaterniond> testAttitudes() {
  return {
      Eigen::Quaterniond::Identity(),
      Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0),  // 180 deg about x
      Eigen::Quaterniond(0.0, 0.0, 1.0, 0.0),  // 180 deg about y
      Eigen::Quaterniond(0.0, 0.0, 0.0, 1.0),  // 180 deg about z
      Eigen::Quaterniond(0.5, 0.5, 0.5, 0.5),
      Eigen::Quaterniond(0.5, -0.5, 0.5, -0.5),
      Eigen::Quaterniond(Eigen::AngleAxisd(2.0, Eigen::Vector3d(1.0, -2.0, 0.5).normalized())),
      Eigen::Quaterniond(Eigen::AngleAxisd(-1.2, Eigen::Vector3d(0.3, 0.4, -2.0).normalized()))};
}

bool isLimited(const Eigen::Vector3d& rate) {
  const Eigen::Vector3d limit = defaultAttitudeThrustConfig().normal.rate_limit_rad_s;
  return (rate.cwiseAbs() - limit).maxCoeff() > -1e-9;
}

TEST(AttitudeController, Px4StyleConvergenceAllPairsNegatedEveryStep) {
  const std::vector<Eigen::Quaterniond> attitudes = testAttitudes();
  constexpr double kDt = 0.005;
  constexpr int kMaxSteps = 6000;  // 30 s
  int pairs = 0;
  double slowest_s = 0.0;
  for (const Eigen::Quaterniond& start : attitudes) {
    for (const Eigen::Quaterniond& goal : attitudes) {
      AttitudeController controller = shippedController();
      controller.setAttitudeSetpoint(goal);
      Eigen::Quaterniond q = start;
      double previous_error = errorAngle(q, goal);
      Eigen::Vector3d previous_rate_vector = controller.update(q);
      double previous_rate = previous_rate_vector.norm();
      controller.resetMemory();
      int step = 0;
      for (; step < kMaxSteps && errorAngle(q, goal) > 1e-3; ++step) {
        const Eigen::Vector3d rate = controller.update(q);
        // Once no rate limit binds, the setpoint norm never grows; the error angle falls at
        // every step, limits or not.
        if (!isLimited(previous_rate_vector) && !isLimited(rate)) {
          ASSERT_LE(rate.norm(), previous_rate + 1e-9) << "pair " << pairs << " step " << step;
        }
        previous_rate_vector = rate;
        q = negated(integrate(q, rate, kDt));
        const double error = errorAngle(q, goal);
        ASSERT_LT(error, previous_error) << "pair " << pairs << " step " << step;
        previous_error = error;
        previous_rate = rate.norm();
      }
      EXPECT_LE(errorAngle(q, goal), 1e-3) << "pair " << pairs << " did not reach its goal";
      slowest_s = std::max(slowest_s, step * kDt);
      ++pairs;
    }
  }
  EXPECT_EQ(pairs, 64);
  std::printf("[ figures  ] 64 start/goal pairs reach 1e-3 rad, slowest in %.2f s\n", slowest_s);
}

TEST(AttitudeController, SameCommandForMinusQOutsideTheBand) {
  std::mt19937_64 rng(5);
  int compared = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Quaterniond q = randomAttitude(rng);
    const Eigen::Quaterniond q_des = randomAttitude(rng);
    const Eigen::Quaterniond prior = randomAttitude(rng);  // leaves some memory behind
    AttitudeController a = shippedController();
    AttitudeController b = shippedController();
    a.setAttitudeSetpoint(q_des);
    b.setAttitudeSetpoint(q_des);
    // Different memories in a and b: one primed with `prior`, the other with -prior's opposite
    // attitude. Outside the bands the memory must not matter.
    a.update(prior);
    b.update(prior.conjugate());
    const Eigen::Vector3d rate_a = a.update(q);
    const Eigen::Vector3d rate_b = b.update(negated(q));
    if (a.lastTerms().tilt_held || a.lastTerms().yaw_held || b.lastTerms().tilt_held ||
        b.lastTerms().yaw_held) {
      continue;
    }
    ++compared;
    ASSERT_LT((rate_a - rate_b).norm(), 1e-12) << i;
    // A fresh controller too.
    AttitudeController c = shippedController();
    c.setAttitudeSetpoint(negated(q_des));
    ASSERT_LT((c.update(q) - rate_a).norm(), 1e-12) << i;
  }
  EXPECT_GT(compared, 18000);
  // Inside the band, with the same memory, -q still gives the same command (the memory is a
  // physical direction, not a quaternion sign).
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Quaterniond q_des = randomAttitude(rng);
    const Eigen::Vector3d axis(std::cos(i * 0.1), std::sin(i * 0.1), 0.0);
    const Eigen::Quaterniond q =
        q_des * Eigen::Quaterniond(Eigen::AngleAxisd(kPi - 5.0 * kDeg * std::sin(i * 1.0), axis));
    AttitudeController a = shippedController();
    a.setAttitudeSetpoint(q_des);
    a.update(q_des * Eigen::Quaterniond(Eigen::AngleAxisd(kPi - 0.1, axis)));
    AttitudeController b = a;
    const Eigen::Vector3d rate_a = a.update(q);
    const Eigen::Vector3d rate_b = b.update(negated(q));
    ASSERT_TRUE(a.lastTerms().tilt_held) << i;
    ASSERT_LT((rate_a - rate_b).norm(), 1e-12) << i;
  }
}

// V = 1 - |q_err,0| (full error, eq. 14) along the flow of the shipped controller.
void checkLyapunov(const ControlProfileParams& profile, double hysteresis, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  constexpr double kDt = 0.001;
  double worst_increase = -1.0;
  for (int run = 0; run < 300; ++run) {
    AttitudeController controller;
    controller.setProportionalGain(profile.attitude_gain_1_s, profile.yaw_weight);
    controller.setRateLimit(profile.rate_limit_rad_s);
    controller.setSignHysteresis(hysteresis);
    const Eigen::Quaterniond q_des = randomAttitude(rng);
    controller.setAttitudeSetpoint(q_des);
    Eigen::Quaterniond q = randomAttitude(rng);
    double v = 1.0 - std::abs((q.conjugate() * q_des).w());
    for (int step = 0; step < 3000 && v > 1e-10; ++step) {
      q = integrate(q, controller.update(q), kDt);
      const double v_next = 1.0 - std::abs((q.conjugate() * q_des).w());
      worst_increase = std::max(worst_increase, v_next - v);
      ASSERT_LE(v_next, v + 1e-14) << "run " << run << " step " << step;
      v = v_next;
    }
  }
  EXPECT_LE(worst_increase, 1e-14);
}

TEST(AttitudeController, LyapunovNeverIncreasesRecoveryProfile) {
  checkLyapunov(defaultAttitudeThrustConfig().recovery, 0.1, 11);
}

TEST(AttitudeController, LyapunovNeverIncreasesNormalProfile) {
  checkLyapunov(defaultAttitudeThrustConfig().normal, 0.1, 12);
}

TEST(AttitudeController, LyapunovNeverIncreasesBaseline) {
  checkLyapunov(baselineAttitudeThrustConfig().normal, 0.1, 13);
}

// Counts reversals of the command (consecutive setpoints pointing more than 90 deg apart) for a
// vehicle held near a 180 deg error with estimator noise.
int reversals(double hysteresis, const Eigen::Vector3d& error_axis, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.5 * kDeg);  // per-axis attitude noise [rad]
  AttitudeController controller = shippedController();
  controller.setSignHysteresis(hysteresis);
  const Eigen::Quaterniond q_des = Eigen::Quaterniond::Identity();
  controller.setAttitudeSetpoint(q_des);
  const Eigen::Quaterniond q_true(Eigen::AngleAxisd(kPi, error_axis.normalized()));
  Eigen::Vector3d previous = Eigen::Vector3d::Zero();
  int count = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d n(noise(rng), noise(rng), noise(rng));
    Eigen::Quaterniond q = q_true * Eigen::Quaterniond(Eigen::AngleAxisd(n.norm(), n.normalized()));
    if (i % 2 == 1) {
      q = negated(q);  // the estimator's sign is arbitrary too
    }
    const Eigen::Vector3d rate = controller.update(q);
    if (i > 0 && rate.dot(previous) < 0.0) {
      ++count;
    }
    previous = rate;
  }
  return count;
}

TEST(AttitudeController, HysteresisStopsChatterNear180Degrees) {
  const std::vector<Eigen::Vector3d> axes{Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(),
                                          Eigen::Vector3d::UnitZ(), Eigen::Vector3d(1, 1, 0),
                                          Eigen::Vector3d(1, -1, 0)};
  for (std::size_t i = 0; i < axes.size(); ++i) {
    const int with = reversals(0.1, axes[i], 100 + i);
    const int without = reversals(0.0, axes[i], 100 + i);
    std::printf(
        "[ figures  ] 180 deg about (%.0f %.0f %.0f), 1.5 deg noise, 2000 samples: %d "
        "command reversals with hysteresis 0.1, %d without\n",
        axes[i].x(), axes[i].y(), axes[i].z(), with, without);
    EXPECT_EQ(with, 0) << i;
    EXPECT_GT(without, 200) << i;
  }
}

TEST(AttitudeController, Exactly180DegreesTiltIsDefined) {
  AttitudeController controller = shippedController();
  controller.setAttitudeSetpoint(Eigen::Quaterniond::Identity());
  // Inverted by a roll: a half turn about body x, whatever the sign of q.
  const Eigen::Vector3d a = controller.update(Eigen::Quaterniond(0.0, 1.0, 0.0, 0.0));
  controller.resetMemory();
  const Eigen::Vector3d b = controller.update(Eigen::Quaterniond(0.0, -1.0, 0.0, 0.0));
  EXPECT_GT(a.x(), 1.0);
  EXPECT_NEAR(a.y(), 0.0, 1e-12);
  EXPECT_NEAR(a.z(), 0.0, 1e-12);
  EXPECT_LT((a - b).norm(), 1e-12);
  // Inverted with a diagonal axis: the half turn about that axis (no yaw left at the end).
  controller.resetMemory();
  const double s = std::sqrt(0.5);
  const Eigen::Vector3d c = controller.update(Eigen::Quaterniond(0.0, -s, s, 0.0));
  EXPECT_NEAR(c.x(), -c.y(), 1e-12);
  EXPECT_NEAR(c.z(), 0.0, 1e-12);
  EXPECT_GT(c.norm(), 1.0);
  EXPECT_NEAR(controller.lastTerms().tilt_rad, kPi, 1e-9);
}

TEST(AttitudeController, RateLimitKeepsTheTiltAxis) {
  AttitudeController controller;
  controller.setProportionalGain(Eigen::Vector3d(20.0, 20.0, 5.0), 0.4);
  const Eigen::Vector3d limit(1.0, 2.0, 0.5);
  controller.setRateLimit(limit);
  controller.setAttitudeSetpoint(Eigen::Quaterniond::Identity());
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  const Eigen::Vector3d rate =
      controller.update(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, axis)) *
                        Eigen::Quaterniond(Eigen::AngleAxisd(1.5, Eigen::Vector3d::UnitZ())));
  EXPECT_LE(std::abs(rate.x()), limit.x() + 1e-12);
  EXPECT_LE(std::abs(rate.y()), limit.y() + 1e-12);
  EXPECT_NEAR(std::abs(rate.z()), limit.z(), 1e-12);
  // The unlimited roll/pitch setpoint of the same error, for the direction.
  AttitudeController unlimited;
  unlimited.setProportionalGain(Eigen::Vector3d(20.0, 20.0, 5.0), 0.4);
  unlimited.setRateLimit(Eigen::Vector3d::Constant(1e9));
  const Eigen::Vector3d free_rate =
      unlimited.update(Eigen::Quaterniond(Eigen::AngleAxisd(1.0, axis)) *
                       Eigen::Quaterniond(Eigen::AngleAxisd(1.5, Eigen::Vector3d::UnitZ())));
  const Eigen::Vector2d d = rate.head<2>().normalized();
  const Eigen::Vector2d e = free_rate.head<2>().normalized();
  EXPECT_NEAR(d.dot(e), 1.0, 1e-12);
  EXPECT_NEAR(std::max(std::abs(rate.x()), std::abs(rate.y()) / 2.0), 1.0, 1e-12);
}

}  // namespace
}  // namespace qrecover::control
