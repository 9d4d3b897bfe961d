// Falsification of the recovery capture set (issue 6): states sampled inside the shipped guard
// table's set, each flown by the shipped recovery controller (AttitudeThrustController, recovery
// profile, the loop core's own configuration) on the full nonlinear plant (6-DoF rigid body with
// gyroscopic coupling, motors with their lag from the idling throttle, battery sag, drag), must
// all reach the recovery target set (tilt <= 3 deg and roll/pitch rates <= 15 deg/s) within the
// configured horizon. The controller reads the plant's true attitude and rates: the estimator's
// error is not part of the set's model (its IMU-side tests bound it), so this flies exactly what
// the set claims.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "config/Config.hpp"
#include "control/AttitudeController.hpp"
#include "control/AttitudeThrustController.hpp"
#include "control/FlightModes.hpp"
#include "daemon/core/LoopCore.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "tools/plant/Quadrotor.hpp"

namespace qrecover::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

struct Flight {
  bool reached = false;
  double time_s = 0.0;
};

// One flight from tilt `tilt_rad` about body axis `axis` (0 x, 1 y) at rate `rate_rad_s` about it,
// heading `yaw_rad`, the motors at the idling throttle (IDLING's), until the target or the horizon.
Flight fly(const config::Config& config, int axis, double tilt_rad, double rate_rad_s,
           double yaw_rad, double horizon_s) {
  const daemon::LoopCoreConfig core = daemon::loopCoreConfigFrom(config);
  control::AttitudeThrustController controller(core.controller);
  plant::Quadrotor quad{plant::QuadrotorParams{}};
  const Eigen::Vector3d body_axis = axis == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  plant::RigidBodyState state;
  state.position_m = {0.0, 0.0, -50.0};
  state.q_world_from_body =
      Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(tilt_rad, body_axis);
  state.rate_rad_s = rate_rad_s * body_axis;
  quad.setState(state);
  const double idling = config.recovery.idling_throttle;
  quad.setMotorCommands({idling, idling, idling, idling});
  std::array<double, 4> speeds{};
  for (int i = 0; i < 4; ++i) {
    speeds.at(static_cast<std::size_t>(i)) = quad.motor(i).targetSpeedRadS(quad.batteryVoltageV());
  }
  quad.setMotorSpeedsRadS(speeds);

  // RECOVERY's setpoint: level, the heading of the moment it started (LoopCore).
  const Eigen::Quaterniond setpoint = control::levelAttitudeOf(state.q_world_from_body);
  const double dt = 1.0 / config.loop.rate_hz;
  Flight flight;
  for (double t = 0.0; t <= horizon_s + 1e-9; t += dt) {
    const plant::RigidBodyState& s = quad.state();
    const control::GuardState g = control::tiltCoordinates(s.q_world_from_body, s.rate_rad_s);
    if (g.tilt_rad.cwiseAbs().maxCoeff() <= config.recovery.target_tilt_deg * kDeg &&
        g.rate_rad_s.cwiseAbs().maxCoeff() <= config.recovery.target_rate_deg_s * kDeg) {
      flight.reached = true;
      flight.time_s = t;
      return flight;
    }
    control::ControlInput in;
    in.q_world_from_body = s.q_world_from_body;
    in.rate_rad_s = s.rate_rad_s;
    in.q_setpoint = setpoint;
    in.collective_thrust_n = core.hover_thrust_n;
    in.battery_voltage_v = quad.batteryVoltageV();
    in.dt_s = dt;
    in.profile = control::ControlProfile::kRecovery;
    const control::ControlOutput out = controller.step(in);
    quad.setMotorCommands(out.command_0_1);
    quad.advance(dt);
  }
  return flight;
}

TEST(GuardFalsification, StatesInsideTheCaptureSetReachTheTargetWithinTheHorizon) {
  const config::Config config = config::defaults();
  const daemon::RecoveryGuardLoad guard = daemon::loadRecoveryGuard(config, {});
  ASSERT_TRUE(guard.table) << guard.error;
  const control::GuardTable& table = *guard.table;
  const double horizon_s = config.reachability.horizon_s;
  const double rate_max = config.reachability.rate_max_deg_s * kDeg;

  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> tilt(-kPi, kPi);
  std::uniform_real_distribution<double> rate(-rate_max, rate_max);
  std::uniform_real_distribution<double> yaw(-kPi, kPi);
  constexpr int kSamples = 400;
  int flown = 0;
  int reached = 0;
  int rejected = 0;
  double slowest_s = 0.0;
  while (flown < kSamples) {
    const double th = tilt(rng);
    const double w = rate(rng);
    if (table.axisValue(th, w) > 0.0) {
      ++rejected;
      continue;
    }
    const int axis = flown % 2;
    const Flight f = fly(config, axis, th, w, yaw(rng), horizon_s);
    ++flown;
    if (f.reached) {
      ++reached;
      slowest_s = std::max(slowest_s, f.time_s);
    } else {
      ADD_FAILURE() << "axis " << axis << " from tilt " << th / kDeg << " deg, rate " << w / kDeg
                    << " deg/s (V = " << table.axisValue(th, w)
                    << ") did not reach the target within " << horizon_s << " s";
    }
  }
  std::printf(
      "falsification: %d states inside the set (%d drawn outside it), %d reached the "
      "target within %.2f s, slowest %.3f s\n",
      flown, rejected, reached, horizon_s, slowest_s);
  EXPECT_EQ(reached, flown);
  EXPECT_GT(rejected, 0) << "the set is not the whole grid: the test can fail";
}

// The converse, so that the check above can fail: states well outside the set (upside down
// and turning away from level) are not all captured within the horizon.
TEST(GuardFalsification, StatesFarOutsideTheSetAreNotAllCaptured) {
  const config::Config config = config::defaults();
  const daemon::RecoveryGuardLoad guard = daemon::loadRecoveryGuard(config, {});
  ASSERT_TRUE(guard.table) << guard.error;
  const double th = 150.0 * kDeg;
  const double w = 900.0 * kDeg;  // away from level
  ASSERT_GT(guard.table->axisValue(th, w), 0.0);
  const Flight f = fly(config, 0, th, w, 0.0, 0.3);
  EXPECT_FALSE(f.reached);
}

}  // namespace
}  // namespace qrecover::sim
