// The learnt hover thrust on the loop core and the plant: the shipped 2.0 m/s wall hit flown
// with the plant's mass 20 % above and below the config's (the config unchanged), and with a
// sagging battery, must hold its height with the IMU alone after the recovery: at most 0.3 m
// gained or lost in the 3 s after the vehicle is back in the target set. Prints each run's
// figures (the height change, the learnt ratio, what the baseline does on the same case).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "config/Config.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::sim {
namespace {

struct HeightHold {
  ExperimentResult result;
  double worst_change_m = 0.0;  ///< largest |z - z at the target set| in the 3 s after [m]
  double final_ratio = 0.0;     ///< the learnt H / H_nom at the end
};

struct Case {
  double mass_ratio = 1.0;   ///< plant mass / config mass
  double initial_soc = 1.0;  ///< the battery's state of charge at the start
  bool recovery = true;
};

HeightHold fly(const Case& c) {
  ExperimentSpec spec;
  spec.config = config::defaults();
  spec.config.recovery.enabled = c.recovery;
  spec.scenario = plant::loadScenario(std::string(QRECOVER_SCENARIOS) + "/wall_2p0.toml");
  spec.scenario.physics.mass.mass_kg *= c.mass_ratio;
  spec.scenario.physics.battery.initial_soc = c.initial_soc;
  spec.after_s = 4.0;
  std::vector<std::pair<double, double>> heights;  // (time since the release, z down)
  double ratio = 0.0;
  std::int64_t release_ns = 0;
  spec.on_step = [&](std::int64_t time_ns, const plant::Quadrotor& q) {
    if (release_ns == 0) {
      release_ns = time_ns + static_cast<std::int64_t>(spec.hold_s * 1e9);
    }
    heights.emplace_back(static_cast<double>(time_ns - release_ns) * 1e-9,
                         q.state().position_m.z());
  };
  spec.on_record = [&](const daemon::Record& r) {
    if (r.kind == daemon::Record::Kind::kCycle) {
      ratio = r.cycle.hover_thrust_ratio;
    }
  };
  HeightHold hold;
  hold.result = runExperiment(spec);
  hold.final_ratio = ratio;
  const ExperimentResult& r = hold.result;
  const double t0 = r.impact_s + r.time_to_target_s;
  double z0 = 0.0;
  for (const auto& [t, z] : heights) {
    if (t >= t0 && z0 == 0.0) {
      z0 = z;
    }
    if (t >= t0 && t <= t0 + 3.0) {
      hold.worst_change_m = std::max(hold.worst_change_m, std::abs(z - z0));
    }
  }
  std::printf(
      "mass x%.2f, soc %.2f, %s: modes %s, recovered %s in %.3f s, altitude lost %.2f m, "
      "crashed %s; in the 3 s after the target set the height changed by at most %.3f m; learnt "
      "hover ratio %.3f\n",
      c.mass_ratio, c.initial_soc, c.recovery ? "recovery" : "baseline", r.modeSequence().c_str(),
      r.recovered ? "yes" : "no", r.time_to_target_s, r.altitude_lost_m, r.crashed ? "yes" : "no",
      hold.worst_change_m, hold.final_ratio);
  return hold;
}

void expectHeldHeight(const Case& c) {
  const HeightHold hold = fly(c);
  ASSERT_TRUE(hold.result.recovered);
  EXPECT_FALSE(hold.result.crashed);
  EXPECT_LE(hold.worst_change_m, 0.3);
  EXPECT_NEAR(hold.final_ratio, c.mass_ratio, 0.05 * c.mass_ratio);
}

TEST(HoverThrust, TwentyPercentHeavierHoldsItsHeightAfterTheRecovery) {
  expectHeldHeight({.mass_ratio = 1.2});
}

TEST(HoverThrust, TwentyPercentLighterHoldsItsHeightAfterTheRecovery) {
  expectHeldHeight({.mass_ratio = 0.8});
}

TEST(HoverThrust, HeavierOnASaggingBatteryHoldsItsHeightAfterTheRecovery) {
  // 20 % charge left: the pack's voltage sags under the hover current.
  expectHeldHeight({.mass_ratio = 1.2, .initial_soc = 0.2});
}

}  // namespace
}  // namespace qrecover::sim
