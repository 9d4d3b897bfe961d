// The paper's four experiments (§5), in process on the loop core and the plant: the 0.5 and
// 2.0 m/s wall hits, each with the baseline (recovery off: the normal controller alone with
// PX4-like limits) and with the recovery strategy. Prints each run's figures: the time from the
// impact to the recovery target set, the peak tilt and rate, the altitude lost.
//
// What the baseline does here is its own outcome, asserted as measured: on this plant the
// PX4-like controller, which never lets go of the vehicle, also levels it after both hits. With
// the recovery capture set as the IDLING -> RECOVERY guard the strategy switches to RECOVERY as
// soon as the contact has ended (the state is already inside the set), so at 2.0 m/s it rolls
// less and loses less height than the baseline.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "config/Config.hpp"
#include "config/ShippedConfigFile.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "tools/sim/ClosedLoopSim.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::sim {
namespace {

ExperimentResult fly(const char* scenario, bool recovery) {
  ExperimentSpec spec;
  spec.config = config::defaults();
  spec.config.recovery.enabled = recovery;
  spec.scenario = plant::loadScenario(std::string(QRECOVER_SCENARIOS) + "/" + scenario);
  const ExperimentResult r = runExperiment(spec);
  std::printf(
      "%s %s: impact at %.3f s, detected %.1f ms later; modes %s; recovered %s in %.3f s; peak "
      "tilt %.1f deg, peak rate %.0f deg/s, altitude lost %.2f m, crashed %s\n",
      scenario, recovery ? "recovery" : "baseline", r.impact_s, r.detection_delay_s * 1e3,
      r.modeSequence().c_str(), r.recovered ? "yes" : "no", r.time_to_target_s, r.peak_tilt_deg,
      r.peak_rate_deg_s, r.altitude_lost_m, r.crashed ? "yes" : "no");
  for (const ModeStep& m : r.modes) {
    std::printf("  %+.3f s -> %s (%s), guard %.3f, true tilt %.1f %.1f deg, rate %.0f %.0f deg/s\n",
                m.time_s, control::toString(m.to), control::toString(m.cause), m.guard_value,
                m.truth.tilt_rad.x() * 57.29578, m.truth.tilt_rad.y() * 57.29578,
                m.truth.rate_rad_s.x() * 57.29578, m.truth.rate_rad_s.y() * 57.29578);
  }
  return r;
}

TEST(PaperExperiments, HalfAMetrePerSecondWithRecovery) {
  const ExperimentResult r = fly("wall_0p5.toml", true);
  ASSERT_TRUE(r.armed);
  ASSERT_TRUE(r.impact);
  EXPECT_GE(r.detection_delay_s, 0.0);
  EXPECT_LT(r.detection_delay_s, 0.005);
  EXPECT_TRUE(r.recovered);
  EXPECT_FALSE(r.crashed);
  EXPECT_EQ(r.modeSequence(), "NORMAL>COLLISION>RECOVERY>NORMAL") << "a weak hit skips IDLING";
}

TEST(PaperExperiments, TwoMetresPerSecondWithRecovery) {
  const ExperimentResult r = fly("wall_2p0.toml", true);
  ASSERT_TRUE(r.armed);
  ASSERT_TRUE(r.impact);
  EXPECT_LT(r.detection_delay_s, 0.005);
  EXPECT_TRUE(r.recovered);
  EXPECT_FALSE(r.crashed);
  EXPECT_EQ(r.modeSequence(), "NORMAL>COLLISION>IDLING>RECOVERY>NORMAL");
  // IDLING ends on the recovery capture set's table, not on the timeout, and the true
  // state at the switch lies inside that set.
  ASSERT_EQ(r.modes.size(), 4U);
  const ModeStep& to_recovery = r.modes[2];
  EXPECT_EQ(to_recovery.cause, control::ModeCause::kGuardHolds);
  EXPECT_LE(to_recovery.guard_value, 0.0);
  const daemon::RecoveryGuardLoad guard =
      daemon::loadRecoveryGuard(config::defaults(), qrecover::config::shippedConfigFile());
  ASSERT_TRUE(guard.table) << guard.error;
  EXPECT_LE(guard.table->value(to_recovery.truth), 0.0)
      << "true tilt " << to_recovery.truth.tilt_rad.transpose() << " rad, rate "
      << to_recovery.truth.rate_rad_s.transpose() << " rad/s";
}

// The 2.0 m/s experiment's vehicle flies nose east (true yaw 90 deg) while its estimator, which has
// no magnetometer, calls the heading at start 0: the setpoint's yaw 0 in that frame holds the
// heading it was released with, through the hit and for seconds after the recovery.
TEST(PaperExperiments, TheVehicleKeepsItsHeadingThroughAndAfterTheRecovery) {
  ExperimentSpec spec;
  spec.config = config::defaults();
  spec.scenario = plant::loadScenario(std::string(QRECOVER_SCENARIOS) + "/wall_2p0.toml");
  spec.after_s = 6.0;
  const double start_yaw_deg = spec.scenario.attitude_rad.z() * 57.29578;
  double last_yaw_deg = 0.0;
  double late_peak_yaw_rate_deg_s = 0.0;
  const std::int64_t late_from_ns =
      ClosedLoopSim::kDefaultStartNs + static_cast<std::int64_t>((spec.hold_s + 3.0) * 1e9);
  spec.on_step = [&](std::int64_t time_ns, const plant::Quadrotor& quad) {
    const Eigen::Matrix3d r = quad.state().q_world_from_body.toRotationMatrix();
    last_yaw_deg = std::atan2(r(1, 0), r(0, 0)) * 57.29578;
    if (time_ns >= late_from_ns) {
      const Eigen::Vector3d rate_world = r * quad.state().rate_rad_s;
      late_peak_yaw_rate_deg_s =
          std::max(late_peak_yaw_rate_deg_s, std::abs(rate_world.z()) * 57.29578);
    }
  };
  const ExperimentResult r = runExperiment(spec);
  std::printf(
      "heading at start %.1f deg, at the end %.1f deg; yaw rate after 3 s at most %.1f deg/s\n",
      start_yaw_deg, last_yaw_deg, late_peak_yaw_rate_deg_s);
  ASSERT_TRUE(r.recovered);
  EXPECT_NEAR(last_yaw_deg, start_yaw_deg, 5.0);
  EXPECT_LT(late_peak_yaw_rate_deg_s, 5.0);
}

TEST(PaperExperiments, HalfAMetrePerSecondBaseline) {
  const ExperimentResult r = fly("wall_0p5.toml", false);
  ASSERT_TRUE(r.impact);
  EXPECT_EQ(r.modeSequence(), "NORMAL") << "collision handling is off";
  EXPECT_TRUE(r.recovered);
}

TEST(PaperExperiments, TwoMetresPerSecondBaseline) {
  const ExperimentResult r = fly("wall_2p0.toml", false);
  ASSERT_TRUE(r.impact);
  EXPECT_EQ(r.modeSequence(), "NORMAL");
  EXPECT_TRUE(r.recovered);
  EXPECT_LT(r.peak_tilt_deg, 90.0) << "the baseline never lets go: it does not roll over";
}

}  // namespace
}  // namespace qrecover::sim
