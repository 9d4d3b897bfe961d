// The closed loop without noise: rigid-body rotation (eq. 5, 8) + AttitudeThrustController in its
// RECOVERY profile (attitude, rate, collective cut, allocation with the motor thrust limits) over
// 10,000 attitudes drawn uniformly on SO(3) with body rates up to 720 deg/s in a uniformly drawn
// direction. Each run must reach the recovery target set (docs/REFERENCE.md §1: tilt within 3 deg,
// roll and pitch rates within 15 deg/s, as the paper's §3.3) and must not turn through more than
// 180 deg beyond what its initial rate forces.
//
// "What the initial rate forces" is measured, not guessed: the same vehicle, rate loop and
// allocation started in the same state but asked for zero rate (omega_des = 0) turns through
// theta_stop = integral |omega| dt before its rate is within 15 deg/s. The bound asserted is
//   theta_travel = integral |omega| dt (start to target set) <= theta_stop + 180 deg.
// The integrator is classic RK4 at 1 ms with the allocated torque held over the step (the
// controller's 1 kHz); translation, motor lag and drag are left out.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <vector>

#include "control/AttitudeThrustController.hpp"

namespace qrecover::control {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kDt = 0.001;
constexpr double kTiltTarget = 3.0 * kDeg;
constexpr double kRateTarget = 15.0 * kDeg;
constexpr double kMaxTime = 3.0;

struct RotState {
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
};

struct RotDerivative {
  Eigen::Vector4d q_dot = Eigen::Vector4d::Zero();
  Eigen::Vector3d w_dot = Eigen::Vector3d::Zero();
};

class Body {
 public:
  explicit Body(const Eigen::Vector3d& inertia) : j_(inertia), j_inv_(inertia.cwiseInverse()) {}
  // eq. 5 and 8 with a torque held over the step.
  RotState step(const RotState& s, const Eigen::Vector3d& torque, double h) const {
    const RotDerivative k1 = derivative(s, torque);
    const RotDerivative k2 = derivative(add(s, k1, 0.5 * h), torque);
    const RotDerivative k3 = derivative(add(s, k2, 0.5 * h), torque);
    const RotDerivative k4 = derivative(add(s, k3, h), torque);
    RotDerivative sum;
    sum.q_dot = (k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot) / 6.0;
    sum.w_dot = (k1.w_dot + 2.0 * k2.w_dot + 2.0 * k3.w_dot + k4.w_dot) / 6.0;
    RotState next = add(s, sum, h);
    next.q.normalize();
    return next;
  }

 private:
  RotDerivative derivative(const RotState& s, const Eigen::Vector3d& torque) const {
    RotDerivative d;
    const Eigen::Quaterniond dq = s.q * Eigen::Quaterniond(0.0, s.w.x(), s.w.y(), s.w.z());
    d.q_dot = 0.5 * Eigen::Vector4d(dq.w(), dq.x(), dq.y(), dq.z());
    d.w_dot = j_inv_.cwiseProduct(torque - s.w.cross(j_.cwiseProduct(s.w)));
    return d;
  }
  static RotState add(const RotState& s, const RotDerivative& d, double h) {
    RotState r;
    r.q = Eigen::Quaterniond(s.q.w() + h * d.q_dot(0), s.q.x() + h * d.q_dot(1),
                             s.q.y() + h * d.q_dot(2), s.q.z() + h * d.q_dot(3));
    r.w = s.w + h * d.w_dot;
    return r;
  }
  Eigen::Vector3d j_;
  Eigen::Vector3d j_inv_;
};

double tiltOf(const Eigen::Quaterniond& q) {
  return std::acos(std::clamp(cosTilt(q), -1.0, 1.0));
}

struct RunResult {
  bool reached = false;
  double time_s = 0.0;
  double travel_rad = 0.0;
  double stop_travel_rad = 0.0;
};

RunResult run(AttitudeThrustController& controller, const Body& body, const RotState& start,
              double collective_n) {
  RunResult result;
  controller.reset();
  ControlInput input;
  input.q_setpoint = levelAttitudeOf(start.q);
  input.collective_thrust_n = collective_n;
  input.battery_voltage_v = 16.0;
  input.dt_s = kDt;
  input.profile = ControlProfile::kRecovery;
  RotState s = start;
  for (int i = 0; i < static_cast<int>(kMaxTime / kDt); ++i) {
    if (tiltOf(s.q) <= kTiltTarget && s.w.head<2>().cwiseAbs().maxCoeff() <= kRateTarget) {
      result.reached = true;
      result.time_s = i * kDt;
      break;
    }
    input.q_world_from_body = s.q;
    input.rate_rad_s = s.w;
    const ControlOutput out = controller.step(input);
    const double w0 = s.w.norm();
    s = body.step(s, out.torque_allocated_n_m, kDt);
    result.travel_rad += 0.5 * (w0 + s.w.norm()) * kDt;
  }

  // The same start asked for zero rate: what the initial rate forces.
  const AttitudeThrustConfig& config = controller.config();
  RateControllerParams rate_params;
  rate_params.rate_gain_1_s = config.recovery.rate_gain_1_s;
  rate_params.inertia_kg_m2 = config.airframe.inertia_kg_m2.asDiagonal();
  RateController rate(rate_params);
  const ThrustAllocator& allocator = controller.allocator();
  const ThrustLimits limits = controller.motorModel().limits(16.0);
  s = start;
  for (int i = 0; i < static_cast<int>(kMaxTime / kDt) && s.w.norm() > kRateTarget; ++i) {
    const RateControlTerms terms = rate.update(Eigen::Vector3d::Zero(), s.w, kDt, {});
    const double collective =
        recoveryCollective(config.recovery.collective, collective_n, 4.0 * limits.min_n, s.q);
    const AllocationResult allocation =
        allocator.allocate(terms.torque_n_m, collective, limits, true);
    const double w0 = s.w.norm();
    s = body.step(s, allocation.torque_n_m, kDt);
    result.stop_travel_rad += 0.5 * (w0 + s.w.norm()) * kDt;
  }
  return result;
}

double percentile(std::vector<double> v, double p) {
  std::sort(v.begin(), v.end());
  return v.at(static_cast<std::size_t>(p * static_cast<double>(v.size() - 1)));
}

TEST(ClosedLoop, TenThousandAttitudesAndRatesReachTheTargetSetWithoutUnwinding) {
  const auto wall_start = std::chrono::steady_clock::now();
  const AttitudeThrustConfig config = defaultAttitudeThrustConfig();
  AttitudeThrustController controller(config);
  const Body body(config.airframe.inertia_kg_m2);
  const double hover_n = config.airframe.mass_kg * 9.80665;
  std::mt19937_64 rng(2024);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);

  constexpr int kRuns = 10000;
  std::vector<double> times;
  double worst_excess = -1e9;
  double worst_travel = 0.0;
  int failed = 0;
  for (int r = 0; r < kRuns; ++r) {
    RotState start;
    start.q = Eigen::Quaterniond(normal(rng), normal(rng), normal(rng), normal(rng)).normalized();
    const Eigen::Vector3d dir = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    start.w = dir * (720.0 * kDeg * uniform(rng));
    const RunResult result = run(controller, body, start, hover_n);
    if (!result.reached) {
      ++failed;
      ADD_FAILURE() << "run " << r << " did not reach the target set in " << kMaxTime << " s";
      continue;
    }
    const double excess = result.travel_rad - result.stop_travel_rad;
    EXPECT_LE(excess, kPi) << "run " << r << " turned " << result.travel_rad / kDeg
                           << " deg, its initial rate forces " << result.stop_travel_rad / kDeg;
    worst_excess = std::max(worst_excess, excess);
    worst_travel = std::max(worst_travel, result.travel_rad);
    times.push_back(result.time_s);
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
  EXPECT_EQ(failed, 0);
  ASSERT_FALSE(times.empty());
  std::printf(
      "[ figures  ] %d runs: all reached tilt <= 3 deg, |roll rate|, |pitch rate| <= 15 deg/s; "
      "time to target "
      "median %.3f s, p95 %.3f s, max %.3f s; rotation travelled max %.1f deg; max "
      "(travelled - stopping) %.1f deg (bound 180); wall %.1f s\n",
      kRuns, percentile(times, 0.5), percentile(times, 0.95), percentile(times, 1.0),
      worst_travel / kDeg, worst_excess / kDeg, wall_s);
  EXPECT_LE(percentile(times, 1.0), 2.0);
}

/// NORMAL hovering level for 3 s with motor `weak` (1..4) at `scale` of its thrust: the tilt at
/// the end [rad]. Rotation only, as above; the thrust each motor makes is scaled before the torque.
double tiltWithAWeakMotor(const AttitudeThrustConfig& config, int weak, double scale) {
  AttitudeThrustController controller(config);
  const Body body(config.airframe.inertia_kg_m2);
  ControlInput input;
  input.collective_thrust_n = config.airframe.mass_kg * 9.80665;
  input.dt_s = kDt;
  input.profile = ControlProfile::kNormal;
  RotState s;
  for (int i = 0; i < static_cast<int>(3.0 / kDt); ++i) {
    input.q_world_from_body = s.q;
    input.rate_rad_s = s.w;
    ControlOutput out = controller.step(input);
    out.thrust_n.at(static_cast<std::size_t>(weak - 1)) *= scale;
    s = body.step(s, controller.allocator().torqueOf(out.thrust_n), kDt);
  }
  return tiltOf(s.q);
}

TEST(ClosedLoop, TheRateIntegralHoldsLevelWithAWeakMotor) {
  // Without the integral the rate loop's proportional term balances a motor at 80 % with a
  // standing rate error, and the attitude loop with a standing tilt (about 6 deg); the shipped
  // integral takes the torque up.
  AttitudeThrustConfig proportional = defaultAttitudeThrustConfig();
  proportional.normal.rate_integral_gain_1_s2.setZero();
  for (int motor = 1; motor <= 4; ++motor) {
    const double without = tiltWithAWeakMotor(proportional, motor, 0.8);
    const double with = tiltWithAWeakMotor(defaultAttitudeThrustConfig(), motor, 0.8);
    EXPECT_GT(without, 2.0 * kDeg) << "motor " << motor;
    EXPECT_LT(with, 0.2 * kDeg) << "motor " << motor;
    std::printf(
        "[ figures  ] motor %d at 80 %%: tilt after 3 s %.2f deg without the integral, "
        "%.3f deg with it\n",
        motor, without / kDeg, with / kDeg);
  }
}

}  // namespace
}  // namespace qrecover::control
