// The statistics of the table: percentiles, rates, bands.
#include <gtest/gtest.h>

#include "tools/montecarlo/Summary.hpp"

namespace qrecover::montecarlo {
namespace {

TEST(Summary, PercentileInterpolatesBetweenOrderStatistics) {
  EXPECT_EQ(percentile({}, 0.5), -1.0);
  EXPECT_EQ(percentile({3.0}, 0.95), 3.0);
  EXPECT_DOUBLE_EQ(percentile({4.0, 1.0, 3.0, 2.0}, 0.5), 2.5);
  std::vector<double> hundred;
  for (int i = 0; i <= 100; ++i) {
    hundred.push_back(static_cast<double>(100 - i));
  }
  EXPECT_DOUBLE_EQ(percentile(hundred, 0.95), 95.0);
  EXPECT_DOUBLE_EQ(percentile(hundred, 1.0), 100.0);
}

TEST(Summary, RatesAndTimesCountTheRightRuns) {
  const auto run = [](bool recovered, bool crashed, double time_s, double altitude_m) {
    RunOutcome r;
    r.impact = true;
    r.recovered = recovered;
    r.crashed = crashed;
    r.time_to_target_s = time_s;
    r.altitude_lost_m = altitude_m;
    return r;
  };
  const RunOutcome ok = run(true, false, 0.4, 0.2);
  const RunOutcome ok2 = run(true, false, 0.6, 0.4);
  // Levelled, then sank into the ground: not a success, but levelled.
  const RunOutcome sank = run(false, true, 0.5, 1.9);
  const RunOutcome tumbled = run(false, true, -1.0, 1.9);
  const StrategyStats s = summarise({&ok, &ok2, &sank, &tumbled});
  EXPECT_EQ(s.runs, 4U);
  EXPECT_EQ(s.successes, 2U);
  EXPECT_DOUBLE_EQ(s.success_rate, 0.5);
  EXPECT_DOUBLE_EQ(s.crash_rate, 0.5);
  EXPECT_DOUBLE_EQ(s.levelled_rate, 0.75);
  EXPECT_DOUBLE_EQ(s.time_median_s, 0.5) << "over the successes only";
  EXPECT_DOUBLE_EQ(s.altitude_lost_median_m, (0.4 + 1.9) / 2.0) << "over every impact";
}

TEST(Summary, BandsSplitBySpeedAndIncidence) {
  const std::vector<Band> bands = standardBands();
  ASSERT_EQ(bands.size(), 5U);
  EnvelopeSample s;
  s.speed_m_s = 1.0;
  s.incidence_deg = -31.0;
  EXPECT_TRUE(bands[0].contains(s));
  EXPECT_TRUE(bands[1].contains(s));
  EXPECT_FALSE(bands[2].contains(s));
  EXPECT_FALSE(bands[4].contains(s)) << "beyond 30 deg";
  s.incidence_deg = 30.0;
  s.speed_m_s = 2.0;
  EXPECT_TRUE(bands[2].contains(s));
  EXPECT_TRUE(bands[4].contains(s));
  s.speed_m_s = 2.5;
  EXPECT_TRUE(bands[3].contains(s));
  EXPECT_FALSE(bands[4].contains(s));
}

}  // namespace
}  // namespace qrecover::montecarlo
