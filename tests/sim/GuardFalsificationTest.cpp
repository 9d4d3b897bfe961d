// Falsification of the recovery capture set: states sampled inside the shipped guard
// table's set, each flown by qrecoverd's own loop core (its IMU stage on the emulated
// ICM-42688-P, its estimator, its mode logic, the recovery controller and the allocation, the
// DroneCAN ESC link to the emulated ESCs) on the full nonlinear plant (6-DoF rigid body with
// gyroscopic coupling, motors with their lag and restart delay, battery sag, drag, IMU noise),
// must all reach the recovery target set (tilt <= 3 deg, roll/pitch rates <= 15 deg/s, on the
// plant's truth) within the configured horizon.
//
// How a sampled state is put in front of the loop core: the vehicle is held still at the sampled
// attitude while the loop core comes up (IMU bring-up, gyro bias at rest, the attitude from
// gravity), disarmed. At the release it gets the sampled rate, its motors run at the idling
// throttle (the premise of the guard, which is evaluated in IDLING), and the loop core takes
// over through its in-flight resume (CommandKind::kResumeInFlight), which enters RECOVERY with
// the estimate it has. The resume sends its two zero commands first (an AM32 needs them after an
// arming), so the motors coast a little below idle for 2 ms: slightly harder than the set's
// premise, never easier.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "config/Config.hpp"
#include "config/ConfigLoader.hpp"
#include "config/ShippedConfigFile.hpp"
#include "control/FlightModes.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/sim/ClosedLoopSim.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
constexpr double kHoldS = 1.5;  // > the gyro calibration at rest (ExperimentSpec::hold_s)

struct Flight {
  bool resumed_in_recovery = false;  ///< the loop core entered RECOVERY at the release
  bool reached = false;
  double time_s = 0.0;  ///< release to the target [s]
  control::GuardState estimate_at_release{};
};

// The start: tilt `tilt_rad` about body axis `axis` (0 x, 1 y) after heading `yaw_rad`, turning
// at `rate_rad_s` about that axis, high above any ground.
plant::Scenario startingAt(int axis, double tilt_rad, double rate_rad_s, double yaw_rad) {
  const Eigen::Vector3d body_axis = axis == 0 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Matrix3d r = (Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(tilt_rad, body_axis))
                                .toRotationMatrix();
  const Eigen::Vector3d ypr = r.eulerAngles(2, 1, 0);  // R = Rz(yaw) Ry(pitch) Rx(roll)
  plant::Scenario scenario;
  scenario.source = "falsification";
  scenario.mode = plant::RunMode::kFree;
  scenario.ground = false;
  scenario.position_m = {0.0, 0.0, -50.0};
  scenario.attitude_rad = {ypr.z(), ypr.y(), ypr.x()};
  scenario.rate_rad_s = rate_rad_s * body_axis;
  scenario.duration_s = kHoldS + 2.0;
  return scenario;
}

// `inertia_factor`: the plant's inertia over the airframe's, which the set (and the controller)
// assume; 1 for the real vehicle.
// config_file: where `base` came from (its folder holds a relative guard table).
Flight fly(const config::Config& base, int axis, double tilt_rad, double rate_rad_s, double yaw_rad,
           double horizon_s, double inertia_factor = 1.0,
           const std::filesystem::path& config_file = config::shippedConfigFile()) {
  plant::Scenario scenario = startingAt(axis, tilt_rad, rate_rad_s, yaw_rad);
  scenario.physics.mass.inertia_kg_m2 *= inertia_factor;
  const config::Config config = calibratedFor(base, scenario);
  Flight flight;
  ClosedLoopSim sim(config, scenario, {}, kHoldS, ClosedLoopSim::kDefaultStartNs, config_file);
  const std::int64_t period_ns = 1'000'000'000 / config.loop.rate_hz;
  const std::int64_t release_ns = sim.nowNs() + static_cast<std::int64_t>(kHoldS * 1e9);
  while (sim.nowNs() + period_ns < release_ns) {
    sim.step();
  }
  if (sim.core().imu().status != daemon::ImuStatus::kReady) {
    ADD_FAILURE() << "the IMU stage is not ready after the " << kHoldS << " s hold";
    return flight;
  }
  // The step that releases the vehicle is the one the loop core takes over in.
  EXPECT_TRUE(sim.command({.kind = daemon::CommandKind::kResumeInFlight, .request_id = 7}));
  sim.step();
  flight.resumed_in_recovery = sim.core().state() == daemon::VehicleState::kArmed &&
                               sim.core().mode() == control::FlightMode::kRecovery;
  flight.estimate_at_release =
      control::tiltCoordinates(sim.core().imu().attitude, sim.core().imu().rate_rad_s);

  plant::Quadrotor& quad = sim.quadrotor();
  const double idling = config.recovery.idling_throttle;
  quad.setMotorCommands({idling, idling, idling, idling});
  std::array<double, 4> speeds{};
  for (std::size_t i = 0; i < speeds.size(); ++i) {
    speeds[i] = quad.motor(static_cast<int>(i)).targetSpeedRadS(quad.batteryVoltageV());
  }
  quad.setMotorSpeedsRadS(speeds);

  for (double t = 0.0; t <= horizon_s + 1e-9; t += 1.0 / config.loop.rate_hz) {
    const plant::RigidBodyState& s = sim.quadrotor().state();
    const control::GuardState g = control::tiltCoordinates(s.q_world_from_body, s.rate_rad_s);
    if (g.tilt_rad.cwiseAbs().maxCoeff() <= config.recovery.target_tilt_deg * kDeg &&
        g.rate_rad_s.cwiseAbs().maxCoeff() <= config.recovery.target_rate_deg_s * kDeg) {
      flight.reached = true;
      flight.time_s = t;
      return flight;
    }
    sim.step();
  }
  return flight;
}

// The resume is the test's way into RECOVERY, with no setpoint stream behind it: its setpoint
// timeout (which would end a real takeover in FAILSAFE) is put beyond the horizon.
config::Config falsificationConfig() {
  config::Config config = config::defaults();
  config.command.setpoint_timeout_ms = 5000;
  return config;
}

TEST(GuardFalsification, StatesInsideTheCaptureSetReachTheTargetThroughTheLoopCore) {
  const config::Config config = falsificationConfig();
  const daemon::RecoveryGuardLoad guard =
      daemon::loadRecoveryGuard(config, qrecover::config::shippedConfigFile());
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
  double worst_estimate_error_deg = 0.0;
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
    EXPECT_TRUE(f.resumed_in_recovery) << "axis " << axis << " tilt " << th / kDeg;
    const double estimate_error =
        std::remainder(f.estimate_at_release.tilt_rad[axis] - th, 2.0 * kPi);
    worst_estimate_error_deg = std::max(worst_estimate_error_deg, std::abs(estimate_error) / kDeg);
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
      "falsification through the loop core: %d states inside the set (%d drawn outside it), %d "
      "reached the target within %.2f s, slowest %.3f s; the estimate's tilt at the release was "
      "off by at most %.2f deg\n",
      flown, rejected, reached, horizon_s, slowest_s, worst_estimate_error_deg);
  EXPECT_EQ(reached, flown);
  EXPECT_GT(rejected, 0) << "the set is not the whole grid: the test can fail";
  // The takeover starts from the loop core's own estimate: it must have been the sampled state.
  EXPECT_LT(worst_estimate_error_deg, 2.0);
}

// The converse, so that the check above can fail: a state well outside the set (tilted 120 deg
// and turning away from level at 1500 deg/s) is not captured within 0.2 s by the same loop core.
// The set is conservative (its adversarial 30 % torque error): the real vehicle reaches the target
// from this state in 0.32 s, and from every state outside the set that was probed within 0.33 s.
TEST(GuardFalsification, AStateFarOutsideTheSetIsNotCaptured) {
  const config::Config config = falsificationConfig();
  const daemon::RecoveryGuardLoad guard =
      daemon::loadRecoveryGuard(config, qrecover::config::shippedConfigFile());
  ASSERT_TRUE(guard.table) << guard.error;
  const double th = 120.0 * kDeg;
  const double w = 1500.0 * kDeg;  // away from level
  ASSERT_GT(guard.table->axisValue(th, w), 0.0);
  const Flight f = fly(config, 0, th, w, 0.0, 0.2);
  EXPECT_TRUE(f.resumed_in_recovery);
  EXPECT_FALSE(f.reached);
}

// And a vehicle far weaker than the set assumes (four times the inertia: a quarter of the angular
// acceleration, far beyond the set's 30 % torque error) misses the target from some states inside
// the set: the falsification flights see the difference between a true and a false set.
TEST(GuardFalsification, AVehicleFarWeakerThanTheSetAssumesMissesFromSomeStatesInsideIt) {
  const config::Config config = falsificationConfig();
  const daemon::RecoveryGuardLoad guard =
      daemon::loadRecoveryGuard(config, qrecover::config::shippedConfigFile());
  ASSERT_TRUE(guard.table) << guard.error;
  std::mt19937_64 rng(7);
  const double rate_max = config.reachability.rate_max_deg_s * kDeg;
  std::uniform_real_distribution<double> tilt(-kPi, kPi);
  std::uniform_real_distribution<double> rate(-rate_max, rate_max);
  int flown = 0;
  int missed = 0;
  while (flown < 40) {
    const double th = tilt(rng);
    const double w = rate(rng);
    if (guard.table->axisValue(th, w) > 0.0) {
      continue;
    }
    const Flight f = fly(config, flown % 2, th, w, 0.0, config.reachability.horizon_s, 4.0);
    ++flown;
    missed += f.reached ? 0 : 1;
  }
  std::printf("four times the inertia: %d of %d states inside the set missed the target\n", missed,
              flown);
  EXPECT_GT(missed, 0);
}

// The flip: released upside down at rest, about roll and about pitch and at other headings, the
// recovery controller reaches the target set in at most 0.30 s (the time-optimal bound of this
// airframe is about 0.13 s plus the 25 ms motor lag; docs/REACHABILITY.md, "The flip").
TEST(Flip, From180DegreesInvertedAtRestTheTargetSetInAtMost0p30s) {
  const config::Config config = falsificationConfig();
  double slowest_s = 0.0;
  for (const int axis : {0, 1}) {
    for (const double yaw_deg : {0.0, 40.0}) {
      const Flight f = fly(config, axis, kPi, 0.0, yaw_deg * kDeg, 1.0);
      ASSERT_TRUE(f.resumed_in_recovery);
      EXPECT_TRUE(f.reached) << "axis " << axis << ", yaw " << yaw_deg << " deg";
      EXPECT_LE(f.time_s, 0.30) << "axis " << axis << ", yaw " << yaw_deg << " deg";
      slowest_s = std::max(slowest_s, f.time_s);
    }
  }
  std::printf("180 deg inverted at rest to the target set: slowest %.3f s\n", slowest_s);
}

#ifdef QRECOVER_PROBES
// A measurement, not a check: the flip time from 180, 150 and 90 deg at rest for the config in
// $QRECOVER_FLIP_CONFIG (its guard table next to it). Only in the guard_falsification_probe binary,
// not a ctest test.
TEST(FlipProbe, TimesForTheConfigInTheEnvironment) {
  const char* path = std::getenv("QRECOVER_FLIP_CONFIG");
  ASSERT_NE(path, nullptr);
  const config::LoadResult load = config::loadFile(path);
  ASSERT_TRUE(load.ok());
  config::Config config = *load.config;
  config.command.setpoint_timeout_ms = 5000;
  for (const double tilt_deg : {180.0, 150.0, 90.0}) {
    const Flight f = fly(config, 0, tilt_deg * kDeg, 0.0, 0.0, 1.0, 1.0, path);
    std::printf("%s: from %.0f deg at rest: %s in %.3f s\n", path, tilt_deg,
                f.reached ? "reached" : "NOT reached", f.time_s);
  }
}

#endif  // QRECOVER_PROBES

}  // namespace
}  // namespace qrecover::sim
