// A hit below the CG that pins the vehicle to the wall: draw 140 of the imperfect-vehicle sweep
// (seed 1, written out here: 1.69 m/s at -36.5 deg, the rings 3.8 cm below the CG). The hit rolls
// it to 31 deg, a second contact 0.1 s later rolls it through 90 deg, and RECOVERY's
// differentials then held it at 86 deg against the wall, the rates zero, pressed into it by its
// own thrust and held up by friction, until the end of the flight (docs/REACHABILITY.md, "Hits at
// and below the CG"). Now the mode logic sees it pinned and one motor levers it off.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "control/FlightModes.hpp"
#include "tools/montecarlo/Envelope.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::montecarlo {
namespace {

EnvelopeSample pinnedBelowTheCg() {
  EnvelopeSample s;
  s.index = 140;
  s.speed_m_s = 1.68724;
  s.incidence_deg = -36.5282;
  s.rotor_plane_z_m = -0.0241266;
  s.yaw_deg = 91.0922;
  s.lead_s = 0.114447;
  s.stiffness_n_m = 13105.4;
  s.restitution = 0.628231;
  s.friction = 0.173635;
  s.inertia_scale = {1.13749, 1.02010, 0.922974};
  s.tau_up_scale = 0.784764;
  s.tau_down_scale = 0.774444;
  s.imu_odr_error_ppm = 899.085;
  s.imu_seed = 16906460349435382625ULL;
  s.weak_motor = 4;
  s.weak_motor_scale = 0.995567;
  s.mass_scale = 1.05707;
  s.cg_offset_m = {-0.00959352, -0.00804287, -0.00807783};
  s.hit_height_m = -0.0379040;
  return s;
}

TEST(PinnedToTheWall, TheLeverTakesTheVehicleOffTheWallAndItLevels) {
  sim::ExperimentSpec spec;
  spec.config = strategyConfig(true);
  spec.scenario = collisionScenario(pinnedBelowTheCg());
  std::vector<std::string> causes;
  double pinned_s = -1.0;
  double off_s = -1.0;
  spec.on_record = [&](const daemon::Record& r) {
    if (r.kind != daemon::Record::Kind::kEvent || r.event.kind != daemon::EventKind::kModeChanged) {
      return;
    }
    const double t_s = static_cast<double>(r.event.time_ns) * 1e-9;
    causes.emplace_back(control::toString(r.event.mode_cause));
    if (causes.back() == "pinned") {
      pinned_s = t_s;
    } else if (causes.back() == "off_the_wall") {
      off_s = t_s;
    }
  };
  const sim::ExperimentResult result = sim::runExperiment(spec);
  std::printf(
      "pinned at %.3f s, off the wall at %.3f s, in the target set %.3f s after the impact, "
      "%.2f deg true tilt at the end, %.2f m lost (%s)\n",
      pinned_s, off_s, result.time_to_target_s, result.end_tilt_deg, result.altitude_lost_m,
      result.modeSequence().c_str());
  ASSERT_TRUE(result.impact);
  EXPECT_GT(pinned_s, 0.0) << "the rule saw it pinned";
  EXPECT_GT(off_s, pinned_s) << "and the lever freed it";
  EXPECT_LT(off_s - pinned_s, 0.5);
  EXPECT_TRUE(result.recovered);
  EXPECT_LT(result.end_tilt_deg, 3.0);
  EXPECT_FALSE(result.crashed);
}

}  // namespace
}  // namespace qrecover::montecarlo
