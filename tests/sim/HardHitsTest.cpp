// Wall hits beyond the paper's: at the CG's height (a push with no roll), head-on at 4 m/s (rates
// past the recovery rate limit) and below the CG, each flown in process on the loop core and the
// plant (tools/sim/Experiment) as the Monte Carlo draws them (tools/montecarlo/Envelope: the wall
// x = 1 m, 2 m above the ground, nominal physics here). Prints each flight's figures.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "control/FlightModes.hpp"
#include "tools/montecarlo/Envelope.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::sim {
namespace {

struct Hit {
  double speed_m_s = 2.0;
  double incidence_deg = 0.0;
  double hit_z_m = -0.04;  ///< the rotor plane (the rings) in FRD: negative above the CG
  double yaw_deg = 90.0;   ///< 90: the two left rings lead
};

// The largest roll or pitch body rate of the flight (what the guard's rate axis must cover).
double peakAxisRateDegS = 0.0;

ExperimentResult fly(const Hit& hit, bool recovery) {
  montecarlo::EnvelopeSample sample;
  sample.speed_m_s = hit.speed_m_s;
  sample.incidence_deg = hit.incidence_deg;
  sample.rotor_plane_z_m = hit.hit_z_m;
  sample.hit_height_m = -hit.hit_z_m;  // the rings in the rotor plane, as hit_z_m says
  sample.yaw_deg = hit.yaw_deg;
  ExperimentSpec spec;
  spec.config = montecarlo::strategyConfig(recovery);
  spec.scenario = montecarlo::collisionScenario(sample);
  peakAxisRateDegS = 0.0;
  const bool trace = std::getenv("QRECOVER_TRACE") != nullptr;
  spec.on_step = [trace](std::int64_t time_ns, const plant::Quadrotor& quad) {
    const Eigen::Vector3d w = quad.state().rate_rad_s * 57.29578;
    peakAxisRateDegS = std::max({peakAxisRateDegS, std::abs(w.x()), std::abs(w.y())});
    if (trace && time_ns % 5'000'000 == 0) {
      const plant::RigidBodyState& s = quad.state();
      const control::GuardState g = control::tiltCoordinates(s.q_world_from_body, s.rate_rad_s);
      const std::array<double, 4> c = quad.motorCommands();
      const Eigen::Vector3d f = quad.contactForceWorldN();
      const Eigen::Vector3d thrust_dir = s.q_world_from_body * Eigen::Vector3d(0.0, 0.0, -1.0);
      std::printf("thrust_x %.2f ", thrust_dir.x());
      std::printf(
          "trace %.3f x %.3f z %.3f vx %.2f vz %.2f tilt %.1f %.1f rate %.0f %.0f cmd %.2f "
          "%.2f %.2f %.2f contact %.1f %.1f %.1f\n",
          static_cast<double>(time_ns) * 1e-9, s.position_m.x(), s.position_m.z(),
          s.velocity_m_s.x(), s.velocity_m_s.z(), g.tilt_rad.x() * 57.29578,
          g.tilt_rad.y() * 57.29578, w.x(), w.y(), c[0], c[1], c[2], c[3], f.x(), f.y(), f.z());
    }
  };
  const ExperimentResult r = runExperiment(spec);
  std::printf(
      "%.1f m/s, incidence %.0f deg, hit %+.0f cm (above the CG: -), yaw %.0f deg, %s: modes %s; "
      "recovered %s in %.3f s; peak tilt %.1f deg, peak rate %.0f deg/s, altitude lost %.2f m, "
      "%d more wall contacts, crashed %s; peak roll/pitch rate %.0f deg/s\n",
      hit.speed_m_s, hit.incidence_deg, hit.hit_z_m * 100.0, hit.yaw_deg,
      recovery ? "recovery" : "baseline", r.modeSequence().c_str(), r.recovered ? "yes" : "no",
      r.time_to_target_s, r.peak_tilt_deg, r.peak_rate_deg_s, r.altitude_lost_m, r.wall_contacts,
      r.crashed ? "yes" : "no", peakAxisRateDegS);
  for (const ModeStep& m : r.modes) {
    std::printf("  %+.3f s -> %s (%s), guard %.3f, true rate %.0f %.0f deg/s\n", m.time_s,
                control::toString(m.to), control::toString(m.cause), m.guard_value,
                m.truth.rate_rad_s.x() * 57.29578, m.truth.rate_rad_s.y() * 57.29578);
  }
  return r;
}

bool endedOn(const ExperimentResult& r, control::ModeCause cause) {
  return std::any_of(r.modes.begin(), r.modes.end(),
                     [cause](const ModeStep& m) { return m.cause == cause; });
}

// A hit at the CG's height pushes the vehicle back without turning it: the strategy keeps the
// thrust through COLLISION and skips IDLING, so it loses no more height than the baseline, which
// never lets go of the vehicle.
TEST(HardHits, AHitAtTheCgsHeightLosesNoMoreHeightThanTheBaseline) {
  const Hit hit{.speed_m_s = 2.0, .hit_z_m = 0.0};
  const ExperimentResult strategy = fly(hit, true);
  const ExperimentResult baseline = fly(hit, false);
  ASSERT_TRUE(strategy.impact);
  EXPECT_TRUE(strategy.recovered);
  EXPECT_FALSE(strategy.crashed);
  EXPECT_EQ(strategy.modeSequence().find("IDLING"), std::string::npos) << "no rotation to idle";
  EXPECT_LE(strategy.altitude_lost_m, baseline.altitude_lost_m + 0.01);
}

// A 4 m/s head-on hit above the CG turns the vehicle faster than the recovery rate limit: the
// table's grid covers it, so IDLING ends on the guard (or, beyond the grid, at once), never on its
// timeout.
TEST(HardHits, AFourMetrePerSecondHeadOnHitIsDecidedWithoutTheIdlingTimeout) {
  for (const double speed : {3.5, 4.0}) {
    const ExperimentResult r = fly({.speed_m_s = speed}, true);
    ASSERT_TRUE(r.impact);
    EXPECT_FALSE(endedOn(r, control::ModeCause::kIdlingTimeout)) << speed << " m/s";
    EXPECT_TRUE(r.recovered) << speed << " m/s";
    EXPECT_FALSE(r.crashed) << speed << " m/s";
  }
}

// Below the CG the wall trips the vehicle toward itself (docs/REACHABILITY.md, "Hits at and
// below the CG"). Where the tilt toward the wall stays below about 50 deg the strategy levels it
// off the wall; beyond that the wall's normal force pins the tilt against any differential
// thrust. The three head-on hits 4-5 cm below once got there (revision 262dbab: pinned at about
// 61 deg); since the drag-aided tilt, the rate integral and the learnt hover thrust every hit of
// docs/REACHABILITY.md's table levels.
TEST(HardHits, BelowTheCgTheStrategyLevelsBeforeTheWallPinsTheTilt) {
  for (const Hit& hit :
       {Hit{.speed_m_s = 2.0, .hit_z_m = 0.02},
        Hit{.speed_m_s = 2.0, .hit_z_m = 0.04, .yaw_deg = 45.0},
        Hit{.speed_m_s = 1.0, .hit_z_m = 0.04},
        Hit{.speed_m_s = 2.0, .incidence_deg = 30.0, .hit_z_m = 0.04, .yaw_deg = 60.0},
        Hit{.speed_m_s = 2.0, .hit_z_m = 0.04}, Hit{.speed_m_s = 2.0, .hit_z_m = 0.05},
        Hit{.speed_m_s = 3.0, .hit_z_m = 0.04}}) {
    const ExperimentResult r = fly(hit, true);
    ASSERT_TRUE(r.impact);
    EXPECT_TRUE(r.recovered) << hit.speed_m_s << " m/s, " << hit.hit_z_m << " m, " << hit.yaw_deg;
    EXPECT_FALSE(r.crashed) << hit.speed_m_s << " m/s, " << hit.hit_z_m << " m, " << hit.yaw_deg;
  }
}

// Measurements, not checks: compiled only into hard_hits_probe (tests/sim/CMakeLists.txt, not a
// ctest test), e.g. `cmake --build build --target hard_hits_probe &&
// build/tests/sim/hard_hits_probe --gtest_filter='HardHitsProbe.*'`.
#ifdef QRECOVER_PROBES
// The rates 4 m/s hits produce, over incidence, heading and hit height (what the table's rate
// axis must cover). A sweep, not a check: in the
// hard_hits_probe binary only (below).
TEST(HardHitsProbe, PeakRatesOfFourMetrePerSecondHits) {
  double worst = 0.0;
  for (const double z : {-0.10, -0.06, -0.02, 0.0, 0.02, 0.05}) {
    for (const double incidence : {0.0, 22.5, 45.0}) {
      for (const double yaw : {45.0, 90.0, 135.0}) {
        const ExperimentResult r =
            fly({.speed_m_s = 4.0, .incidence_deg = incidence, .hit_z_m = z, .yaw_deg = yaw}, true);
        (void)r;
        worst = std::max(worst, peakAxisRateDegS);
      }
    }
  }
  std::printf("fastest roll or pitch rate of the 4 m/s hits: %.0f deg/s\n", worst);
}

// One hit from $QRECOVER_HIT = "speed,incidence_deg,hit_z_m,yaw_deg", strategy and baseline: a
// measurement, not a check.
TEST(HardHitsProbe, TheHitInTheEnvironment) {
  const char* text = std::getenv("QRECOVER_HIT");
  ASSERT_NE(text, nullptr);
  Hit hit;
  ASSERT_EQ(std::sscanf(text, "%lf,%lf,%lf,%lf", &hit.speed_m_s, &hit.incidence_deg, &hit.hit_z_m,
                        &hit.yaw_deg),
            4);
  fly(hit, true);
  fly(hit, false);
}

#endif  // QRECOVER_PROBES

}  // namespace
}  // namespace qrecover::sim
