// ThrustAllocator (priorities, idle floor), MotorModel (voltage compensation, RawCommand),
// the recovery collective cut and RateController's anti-windup.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "control/AttitudeThrustController.hpp"
#include "control/CollectiveThrust.hpp"
#include "control/MotorModel.hpp"
#include "control/RateController.hpp"
#include "control/ThrustAllocation.hpp"

namespace qrecover::control {
namespace {

const MotorModel kMotor{};
const ThrustAllocator kAllocator{};

TEST(ThrustAllocation, UnsaturatedIsExactAndMatchesTheGeometry) {
  const ThrustLimits limits = kMotor.limits(16.0);
  const Eigen::Vector3d torque(0.05, -0.03, 0.01);
  const AllocationResult r = kAllocator.allocate(torque, 5.26, limits, true);
  EXPECT_LT((r.torque_n_m - torque).norm(), 1e-12);
  EXPECT_NEAR(r.collective_n, 5.26, 1e-12);
  EXPECT_FALSE(r.status.roll_pitch_saturated || r.status.yaw_saturated ||
               r.status.collective_raised || r.status.collective_lowered);
  // Geometry: a positive roll torque (right side down) comes from the left motors 2 and 3.
  const AllocationResult roll = kAllocator.allocate({0.1, 0.0, 0.0}, 5.26, limits, true);
  EXPECT_GT(roll.thrust_n[1], roll.thrust_n[0]);
  EXPECT_GT(roll.thrust_n[2], roll.thrust_n[3]);
  // Pitch up (positive) from the front motors 1 and 3; positive yaw from the CCW motors 1 and 2.
  const AllocationResult pitch = kAllocator.allocate({0.0, 0.1, 0.0}, 5.26, limits, true);
  EXPECT_GT(pitch.thrust_n[0], pitch.thrust_n[1]);
  EXPECT_GT(pitch.thrust_n[2], pitch.thrust_n[3]);
  const AllocationResult yaw = kAllocator.allocate({0.0, 0.0, 0.01}, 5.26, limits, true);
  EXPECT_GT(yaw.thrust_n[0], yaw.thrust_n[2]);
  EXPECT_GT(yaw.thrust_n[1], yaw.thrust_n[3]);
}

TEST(ThrustAllocation, SaturationKeepsRollPitchDirectionAndHoldsTheLimits) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> torque(-6.0, 6.0);
  std::uniform_real_distribution<double> yaw(-0.5, 0.5);
  std::uniform_real_distribution<double> collective(0.0, 70.0);
  std::uniform_real_distribution<double> voltage(12.0, 16.8);
  int saturated = 0;
  for (int i = 0; i < 20000; ++i) {
    const ThrustLimits limits = kMotor.limits(voltage(rng));
    const Eigen::Vector3d asked(torque(rng), torque(rng), yaw(rng));
    for (const bool shift : {true, false}) {
      const AllocationResult r = kAllocator.allocate(asked, collective(rng), limits, shift);
      for (const double t : r.thrust_n) {
        ASSERT_GE(t, limits.min_n - 1e-12);
        ASSERT_LE(t, limits.max_n + 1e-12);
      }
      // The delivered roll/pitch torque is the asked one scaled by one factor in [0, 1].
      const Eigen::Vector2d a = asked.head<2>();
      const Eigen::Vector2d d = r.torque_n_m.head<2>();
      ASSERT_NEAR(d.x() * a.y() - d.y() * a.x(), 0.0, 1e-9 * a.squaredNorm()) << i;
      ASSERT_GE(d.dot(a), -1e-12);
      ASSERT_LE(d.norm(), a.norm() + 1e-9);
      ASSERT_NEAR(d.norm(), r.status.roll_pitch_scale * a.norm(), 1e-9);
      // Yaw never reverses and never exceeds the request.
      ASSERT_GE(r.torque_n_m.z() * asked.z(), -1e-15);
      ASSERT_LE(std::abs(r.torque_n_m.z()), std::abs(asked.z()) + 1e-12);
      saturated += r.status.roll_pitch_saturated ? 1 : 0;
    }
  }
  EXPECT_GT(saturated, 1000);  // the draw does reach the limits
}

TEST(ThrustAllocation, TheLeverMotorTurnsTheThrustAxisTowardUpOnTheLongestArm) {
  // up_body of a vehicle tilted by `angle` about the body axis `axis`.
  const auto up_body = [](double angle_deg, const Eigen::Vector3d& axis) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(angle_deg * std::numbers::pi / 180.0, axis));
    return Eigen::Vector3d(q.conjugate() * Eigen::Vector3d(0.0, 0.0, -1.0));
  };
  // The front-right corner (motor 1) is lowest when the vehicle turns about (1, -1, 0): motor 1
  // lifts it on the whole arm, at 86 deg as at 30.
  const Eigen::Vector3d diagonal = Eigen::Vector3d(1.0, -1.0, 0.0).normalized();
  EXPECT_EQ(kAllocator.leverMotor(up_body(86.0, diagonal)), 0U);
  EXPECT_EQ(kAllocator.leverMotor(up_body(30.0, diagonal)), 0U);
  EXPECT_EQ(kAllocator.leverMotor(up_body(86.0, -diagonal)), 1U);  // rear-left low: motor 2
  // About (-1, -1, 0) the front-left corner (motor 3) goes down; about (1, 1, 0) the rear-right
  // (motor 4).
  EXPECT_EQ(kAllocator.leverMotor(up_body(60.0, Eigen::Vector3d(-1.0, -1.0, 0.0).normalized())),
            2U);
  EXPECT_EQ(kAllocator.leverMotor(up_body(60.0, Eigen::Vector3d(1.0, 1.0, 0.0).normalized())), 3U);
  // Whatever the axis, the chosen motor's torque toward level is the largest of the four.
  for (double heading_deg = 0.0; heading_deg < 360.0; heading_deg += 7.0) {
    const double h = heading_deg * std::numbers::pi / 180.0;
    const Eigen::Vector3d axis(std::cos(h), std::sin(h), 0.0);
    const Eigen::Vector3d up = up_body(70.0, axis);
    const Eigen::Vector3d levelling = Eigen::Vector3d(0.0, 0.0, -1.0).cross(up);
    const std::size_t chosen = kAllocator.leverMotor(up);
    for (std::size_t i = 0; i < 4; ++i) {
      std::array<double, 4> one{};
      one.at(i) = 1.0;
      std::array<double, 4> best{};
      best.at(chosen) = 1.0;
      EXPECT_GE(kAllocator.torqueOf(best).head<2>().dot(levelling.head<2>()) + 1e-12,
                kAllocator.torqueOf(one).head<2>().dot(levelling.head<2>()))
          << heading_deg << " " << i;
    }
  }
}

TEST(ThrustAllocation, YawIsDroppedFirst) {
  const ThrustLimits limits = kMotor.limits(16.0);
  // Near hover a large roll and a large yaw: roll in full, collective kept, yaw clamped.
  const Eigen::Vector3d asked(0.3, 0.0, 0.2);
  const AllocationResult r = kAllocator.allocate(asked, 5.26, limits, true);
  EXPECT_FALSE(r.status.roll_pitch_saturated);
  EXPECT_NEAR(r.torque_n_m.x(), 0.3, 1e-12);
  EXPECT_NEAR(r.collective_n, 5.26, 1e-9);
  EXPECT_TRUE(r.status.yaw_saturated);
  EXPECT_LT(r.torque_n_m.z(), 0.2);
  EXPECT_GT(r.torque_n_m.z(), 0.0);
  EXPECT_EQ(r.status.axisSaturated(), (std::array<bool, 3>{false, false, true}));
}

TEST(ThrustAllocation, IdleFloorHeldAndCollectiveShiftsForTorque) {
  const ThrustLimits limits = kMotor.limits(16.0);
  // At idle (a cut collective) a roll torque needs the collective raised.
  const AllocationResult up = kAllocator.allocate({0.5, 0.0, 0.0}, 0.0, limits, true);
  EXPECT_NEAR(up.torque_n_m.x(), 0.5, 1e-12);
  EXPECT_TRUE(up.status.collective_raised);
  EXPECT_NEAR(*std::min_element(up.thrust_n.begin(), up.thrust_n.end()), limits.min_n, 1e-12);
  // Baseline (no shifting up): no roll torque at the idle floor, never below it.
  const AllocationResult base = kAllocator.allocate({0.5, 0.0, 0.0}, 0.0, limits, false);
  EXPECT_TRUE(base.status.roll_pitch_saturated);
  for (const double t : base.thrust_n) {
    EXPECT_NEAR(t, limits.min_n, 1e-12);
  }
  // Near full thrust the collective comes down (both modes) to fit the torque.
  const AllocationResult down = kAllocator.allocate({1.0, 0.0, 0.0}, 67.0, limits, false);
  EXPECT_TRUE(down.status.collective_lowered);
  EXPECT_NEAR(down.torque_n_m.x(), 1.0, 1e-12);
  // Full-scale RawCommands stay within idle..8191 and the floor maps to the idle command.
  for (const double t : base.thrust_n) {
    EXPECT_EQ(kMotor.rawCommand(kMotor.commandFor(t, 16.0)), 491);
  }
}

TEST(MotorModel, VoltageCompensation) {
  // command = sqrt(T / T_max) V_nominal / V; thrust = T_max (command V / V_nominal)^2.
  EXPECT_NEAR(kMotor.commandFor(16.95 / 4.0, 16.0), 0.5, 1e-12);
  EXPECT_NEAR(kMotor.commandFor(16.95 / 4.0, 14.0), 0.5 * 16.0 / 14.0, 1e-12);
  for (const double v : {12.0, 14.8, 16.0, 16.8}) {
    for (const double t : {0.5, 1.3, 4.0, 9.0}) {
      EXPECT_NEAR(kMotor.thrustAt(kMotor.commandFor(t, v), v), t, 1e-9) << v << " " << t;
    }
  }
  // The same thrust asks a sagging battery for a larger command.
  EXPECT_GT(kMotor.commandFor(1.3, 13.0), kMotor.commandFor(1.3, 16.0));
  // Full thrust is not reachable at low voltage: the command saturates at 1.
  EXPECT_NEAR(kMotor.commandFor(16.95, 14.0), 1.0, 1e-12);
  EXPECT_NEAR(kMotor.limits(14.0).max_n, 16.95 * (14.0 / 16.0) * (14.0 / 16.0), 1e-12);
  // A missing voltage falls back to nominal.
  EXPECT_DOUBLE_EQ(kMotor.usableVoltage(0.0), 16.0);
  EXPECT_DOUBLE_EQ(kMotor.usableVoltage(std::nan("")), 16.0);
  // RawCommand: rounded, idle floor 491, full scale 8191.
  EXPECT_EQ(kMotor.rawCommand(0.0), 491);
  EXPECT_EQ(kMotor.rawCommand(1.0), 8191);
  EXPECT_EQ(kMotor.rawCommand(0.5), 4096);
  EXPECT_EQ(kMotor.rawCommand(2.0), 8191);
}

TEST(CollectiveThrust, CutWhileInvertedRestoredLevel) {
  const CollectiveThrustParams params;
  const double floor = 0.25;
  const double hover = 5.26;
  EXPECT_NEAR(recoveryCollective(params, hover, floor, Eigen::Quaterniond::Identity()), hover,
              1e-12);
  const Eigen::Quaterniond inverted(Eigen::AngleAxisd(std::numbers::pi, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(recoveryCollective(params, hover, floor, inverted), floor, 1e-12);
  const Eigen::Quaterniond side(Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(recoveryCollective(params, hover, floor, side), floor, 1e-9);
  const Eigen::Quaterniond tilt60(
      Eigen::AngleAxisd(std::numbers::pi / 3, Eigen::Vector3d::UnitX()));
  EXPECT_NEAR(recoveryCollective(params, hover, floor, tilt60), floor + 0.5 * (hover - floor),
              1e-9);
  // Monotone in the tilt.
  double previous = hover + 1.0;
  for (int i = 0; i <= 180; ++i) {
    const Eigen::Quaterniond q(Eigen::AngleAxisd(i * std::numbers::pi / 180.0,
                                                 Eigen::Vector3d(1.0, 1.0, 0.0).normalized()));
    const double f = recoveryCollective(params, hover, floor, q);
    EXPECT_LE(f, previous + 1e-12);
    EXPECT_GE(f, floor);
    previous = f;
  }
}

TEST(RateController, Eq17AndAntiWindup) {
  RateControllerParams params;
  params.integral_gain_1_s2 = Eigen::Vector3d::Constant(50.0);
  params.integral_limit_n_m = Eigen::Vector3d(0.01, 0.01, 0.01);
  RateController rate(params);
  const Eigen::Vector3d sp(1.0, -2.0, 0.5);
  const Eigen::Vector3d w(0.2, 0.3, -0.1);
  const Eigen::Matrix3d j = params.inertia_kg_m2;
  const RateControlTerms t = rate.update(sp, w, 0.0, {false, false, false});
  const Eigen::Vector3d expected = j * params.rate_gain_1_s.cwiseProduct(sp - w) + w.cross(j * w);
  EXPECT_LT((t.torque_n_m - expected).norm(), 1e-15);
  // Integrates, clamps at its limit, does not grow toward the saturated direction (pitch asks
  // for more negative torque, which the allocation could not give).
  for (int i = 0; i < 1000; ++i) {
    rate.update(sp, w, 0.001, {0, -1, 0});
  }
  EXPECT_NEAR(rate.integral().x(), 0.01, 1e-15);
  EXPECT_DOUBLE_EQ(rate.integral().y(), 0.0);
  EXPECT_GT(rate.integral().z(), 0.0);
  // eq. 17 with the integral of the previous step.
  const Eigen::Vector3d before = rate.integral();
  const RateControlTerms held = rate.update(sp, w, 0.001, {0, -1, 0});
  EXPECT_LT((held.torque_n_m - expected - before).norm(), 1e-15);
  rate.resetIntegral();
  EXPECT_EQ(rate.integral(), Eigen::Vector3d::Zero());
}

TEST(RateController, AntiWindupIsDirectionalAndLargeErrorsFade) {
  RateControllerParams params;
  params.integral_gain_1_s2 = Eigen::Vector3d::Constant(30.0);
  RateController rate(params);
  // Saturated positive on roll: a positive error does not wind up, a negative one unwinds.
  rate.update(Eigen::Vector3d(0.5, 0.0, 0.0), Eigen::Vector3d::Zero(), 0.01, {1, 0, 0});
  EXPECT_DOUBLE_EQ(rate.integral().x(), 0.0);
  rate.update(Eigen::Vector3d(-0.5, 0.0, 0.0), Eigen::Vector3d::Zero(), 0.01, {1, 0, 0});
  EXPECT_LT(rate.integral().x(), 0.0);
  rate.resetIntegral();
  // PX4's fade: 100 deg/s integrates at 94 %, 400 deg/s and more not at all.
  const double deg = std::numbers::pi / 180.0;
  const double j = params.inertia_kg_m2(0, 0);
  rate.update(Eigen::Vector3d(100.0 * deg, 0.0, 0.0), Eigen::Vector3d::Zero(), 0.01, {});
  EXPECT_NEAR(rate.integral().x(), (1.0 - 1.0 / 16.0) * j * 30.0 * 100.0 * deg * 0.01, 1e-15);
  rate.resetIntegral();
  rate.update(Eigen::Vector3d(900.0 * deg, -400.0 * deg, 0.0), Eigen::Vector3d::Zero(), 0.01, {});
  EXPECT_EQ(rate.integral(), Eigen::Vector3d::Zero());
  // A profile that holds its integral: neither learns nor forgets.
  rate.update(Eigen::Vector3d(0.1, 0.0, 0.0), Eigen::Vector3d::Zero(), 0.01, {});
  const Eigen::Vector3d learnt = rate.integral();
  params.integrate = false;
  rate.setParams(params);
  const RateControlTerms held =
      rate.update(Eigen::Vector3d(0.3, 0.2, 0.1), Eigen::Vector3d::Zero(), 0.01, {});
  EXPECT_EQ(rate.integral(), learnt);
  EXPECT_TRUE(held.integral_frozen[0] && held.integral_frozen[1] && held.integral_frozen[2]);
}

TEST(AttitudeThrustController, HoverLevelAndRecoveryCutAndVoltage) {
  AttitudeThrustController controller;
  ControlInput in;
  in.collective_thrust_n = 0.536 * 9.80665;
  const ControlOutput level = controller.step(in);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(level.thrust_n[i], in.collective_thrust_n / 4.0, 1e-12);
    EXPECT_GT(level.raw_command[i], 491);
  }
  // A sagging battery: a larger command for the same thrust.
  in.battery_voltage_v = 14.0;
  const ControlOutput sag = controller.step(in);
  EXPECT_GT(sag.raw_command[0], level.raw_command[0]);
  // Inverted in RECOVERY: collective cut to the floor, the allocation raises only what the roll
  // needs; the motors stay at or above idle.
  in.battery_voltage_v = 16.0;
  in.profile = ControlProfile::kRecovery;
  in.q_world_from_body = Eigen::Quaterniond(Eigen::AngleAxisd(3.0, Eigen::Vector3d::UnitX()));
  const ControlOutput inv = controller.step(in);
  EXPECT_NEAR(inv.collective_setpoint_n, 4.0 * controller.motorModel().limits(16.0).min_n, 1e-12);
  const ThrustLimits limits = controller.motorModel().limits(16.0);
  EXPECT_NEAR(*std::min_element(inv.thrust_n.begin(), inv.thrust_n.end()), limits.min_n, 1e-12);
  EXPECT_TRUE(inv.allocation.collective_raised);
  EXPECT_LT(inv.rate_setpoint_rad_s.x(), -1.0);  // rolls back the short way (-x from roll 3 rad)
  EXPECT_LT(inv.torque_allocated_n_m.x(), 0.0);
  EXPECT_LT((inv.torque_allocated_n_m - inv.torque_setpoint_n_m).norm(), 1e-12);
  for (const std::int16_t raw : inv.raw_command) {
    EXPECT_GE(raw, 491);
  }
}

}  // namespace
}  // namespace qrecover::control
