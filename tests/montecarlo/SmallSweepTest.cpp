// A small Monte Carlo sweep of the NOMINAL vehicle (EnvelopeRanges::nominalVehicle(): 0.5-3 m/s,
// the rings in the rotor plane above the CG, no motor, mass or CG error) on the loop core and
// the plant (40 wall hits, each flown with the
// recovery strategy and with the PX4-like baseline, and 10 free-air flights, half of them
// released at up to 60 deg tilt and 720 deg/s per axis), asserting the envelope claims of
// the nominal envelope on these 40 draws (seed 1):
//  - every hit at or below 2 m/s and 30 deg incidence recovers with the strategy (true for
//    these draws; over the default 1000-draw sweep 404 of 406 do: the two others roll past
//    155 deg in IDLING, are hit again in RECOVERY and touch the ground 2 m below before levelling
//    off, see the tool's table);
//  - the detector fires within 5 ms of every impact, never before one, and never in free air;
//  - the strategy succeeds strictly more often than the baseline over the sweep. Measured, not
//    assumed: inside the <= 2 m/s, <= 30 deg envelope both recover every one of these hits (the
//    baseline never lets go of the vehicle and levels it sooner); the strategy wins above 2 m/s,
//    where the baseline levels the vehicle but, with no descent arrest (a constant-thrust
//    setpoint stream), keeps sinking into the ground 2 m below, while the strategy's RECOVERY
//    arrests the descent. Both rates are printed.
#include <gtest/gtest.h>

#include <cstdio>

#include "tools/montecarlo/Summary.hpp"
#include "tools/montecarlo/Sweep.hpp"

namespace qrecover::montecarlo {
namespace {

class SmallSweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    SweepSpec spec;
    spec.seed = 1;
    spec.runs = 40;
    spec.free_air_runs = 10;
    spec.threads = 2;
    spec.ranges = EnvelopeRanges::nominalVehicle();
    sweep_ = new SweepResult(runSweep(spec));
    summary_ = new EnvelopeSummary(summarise(*sweep_));
    std::printf("%s", formatText(*summary_).c_str());
  }
  static void TearDownTestSuite() {
    delete summary_;
    delete sweep_;
  }
  static SweepResult* sweep_;
  static EnvelopeSummary* summary_;
};

SweepResult* SmallSweep::sweep_ = nullptr;
EnvelopeSummary* SmallSweep::summary_ = nullptr;

TEST_F(SmallSweep, EveryRunArmsAndHitsTheWallOnTime) {
  for (const SampleRuns& r : sweep_->collisions) {
    for (const RunOutcome* run : {&r.recovery, &r.baseline}) {
      EXPECT_TRUE(run->armed) << "sample " << r.sample.index;
      ASSERT_TRUE(run->impact) << "sample " << r.sample.index;
      // lead_s is the release-to-impact time along the normal; the frame's nearest feature
      // moves a little as the released vehicle settles.
      EXPECT_GE(run->impact_s, 0.04) << "sample " << r.sample.index;
      EXPECT_LE(run->impact_s, 0.22) << "sample " << r.sample.index;
    }
  }
}

TEST_F(SmallSweep, StrategyRecoversEveryHitUpToTwoMetresPerSecondAndThirtyDegrees) {
  int inside = 0;
  for (const SampleRuns& r : sweep_->collisions) {
    if (r.sample.speed_m_s > 2.0 || std::abs(r.sample.incidence_deg) > 30.0) {
      continue;
    }
    ++inside;
    EXPECT_TRUE(r.recovery.recovered)
        << "sample " << r.sample.index << " at " << r.sample.speed_m_s << " m/s, "
        << r.sample.incidence_deg << " deg: " << r.recovery.modes;
    EXPECT_FALSE(r.recovery.crashed) << "sample " << r.sample.index;
  }
  EXPECT_GE(inside, 10) << "the sweep must reach into the envelope";
}

TEST_F(SmallSweep, DetectorFiresOnEveryImpactWithinMilliseconds) {
  for (const SampleRuns& r : sweep_->collisions) {
    EXPECT_TRUE(r.recovery.detected) << "sample " << r.sample.index;
    EXPECT_GE(r.recovery.detection_delay_s, 0.0) << "sample " << r.sample.index;
    EXPECT_LE(r.recovery.detection_delay_s, 0.005) << "sample " << r.sample.index;
    EXPECT_FALSE(r.recovery.early_alarm) << "sample " << r.sample.index;
  }
}

TEST_F(SmallSweep, NoFalseAlarmInFreeAir) {
  ASSERT_EQ(sweep_->free_air.size(), 10U);
  for (const FreeAirRun& run : sweep_->free_air) {
    EXPECT_TRUE(run.result.armed) << "run " << run.sample.index;
    EXPECT_FALSE(run.result.contact);
    EXPECT_EQ(run.result.collision_events, 0) << "run " << run.sample.index;
    EXPECT_EQ(run.result.false_alarms, 0) << "run " << run.sample.index;
  }
  EXPECT_EQ(summary_->free_air.false_alarm_rate, 0.0);
  EXPECT_GT(summary_->free_air.peak_rate_max_deg_s, 500.0) << "the aggressive releases fly";
}

TEST_F(SmallSweep, StrategySucceedsStrictlyMoreOftenThanTheBaseline) {
  const BandRow& all = summary_->rows.front();
  std::printf("success: strategy %.1f %% (%zu of %zu), baseline %.1f %% (%zu of %zu)\n",
              100.0 * all.recovery.success_rate, all.recovery.successes, all.recovery.runs,
              100.0 * all.baseline.success_rate, all.baseline.successes, all.baseline.runs);
  EXPECT_GT(all.recovery.successes, all.baseline.successes);
  EXPECT_GT(all.recovery_only, all.baseline_only);
  // Where each wins: above 2 m/s the strategy, strictly; at or below 2 m/s and 30 deg the
  // baseline does as well (both recover everything there).
  const BandRow& fast = summary_->rows[3];
  EXPECT_GT(fast.recovery.success_rate, fast.baseline.success_rate);
  const BandRow& envelope = summary_->rows[4];
  EXPECT_EQ(envelope.recovery.success_rate, 1.0);
  EXPECT_EQ(envelope.baseline.success_rate, 1.0);
}

TEST(SweepThreads, ResultDoesNotDependOnTheThreadCount) {
  SweepSpec spec;
  spec.seed = 99;
  spec.runs = 3;
  spec.free_air_runs = 1;
  spec.threads = 1;
  const SweepResult one = runSweep(spec);
  spec.threads = 3;
  const SweepResult three = runSweep(spec);
  ASSERT_EQ(one.collisions.size(), three.collisions.size());
  for (std::size_t i = 0; i < one.collisions.size(); ++i) {
    for (bool recovery : {true, false}) {
      const RunOutcome& a = recovery ? one.collisions[i].recovery : one.collisions[i].baseline;
      const RunOutcome& b = recovery ? three.collisions[i].recovery : three.collisions[i].baseline;
      EXPECT_EQ(a.recovered, b.recovered);
      EXPECT_EQ(a.time_to_target_s, b.time_to_target_s);
      EXPECT_EQ(a.altitude_lost_m, b.altitude_lost_m);
      EXPECT_EQ(a.peak_rate_deg_s, b.peak_rate_deg_s);
      EXPECT_EQ(a.modes, b.modes);
    }
    // Run i alone gives the same as run i in the sweep.
    const RunOutcome alone = flyCollision(drawSample(99, Stream::kCollision, i), true);
    EXPECT_EQ(alone.time_to_target_s, one.collisions[i].recovery.time_to_target_s);
    EXPECT_EQ(alone.peak_tilt_deg, one.collisions[i].recovery.peak_tilt_deg);
  }
  EXPECT_EQ(one.free_air[0].result.peak_residual_m_s2, three.free_air[0].result.peak_residual_m_s2);
}

TEST(SweepThreads, ParallelForRunsEveryIndexOnceAndRethrows) {
  std::vector<int> hits(100, 0);
  parallelFor(hits.size(), 4, [&](std::size_t i) { ++hits[i]; });
  for (int h : hits) {
    EXPECT_EQ(h, 1);
  }
  EXPECT_THROW(parallelFor(10, 2,
                           [](std::size_t i) {
                             if (i == 5) {
                               throw std::runtime_error("run 5");
                             }
                           }),
               std::runtime_error);
}

}  // namespace
}  // namespace qrecover::montecarlo
