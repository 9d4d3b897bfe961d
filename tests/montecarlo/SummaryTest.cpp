// The statistics of the table: percentiles, rates, bands.
#include <gtest/gtest.h>

#include <map>
#include <string>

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

// Drawn samples with made-up outcomes (no flight): every class and bin is counted once.
SweepResult syntheticSweep(std::size_t n) {
  SweepResult sweep;
  for (std::size_t i = 0; i < n; ++i) {
    SampleRuns r;
    r.sample = drawSample(5, Stream::kCollision, i);
    const auto outcome = [](std::size_t k) {
      RunOutcome o;
      o.impact = k % 7 != 0;
      o.time_to_target_s = k % 3 == 0 ? -1.0 : 0.3;
      o.crashed = o.impact && k % 5 == 0;
      o.end_rate_deg_s = k % 2 == 0 ? 5.0 : 40.0;
      o.recovered = o.impact && o.time_to_target_s >= 0.0 && !o.crashed;
      return o;
    };
    r.recovery = outcome(i);
    r.baseline = outcome(i / 2);
    sweep.collisions.push_back(r);
  }
  return sweep;
}

std::size_t classified(const StrategyStats& s) {
  return s.successes + s.no_impact + s.ground_after_level + s.ground_unlevelled + s.never_level;
}

TEST(Summary, EveryRunIsASuccessOrInExactlyOneFailureClass) {
  const EnvelopeSummary summary = summarise(syntheticSweep(300));
  for (const BandRow& row : summary.rows) {
    EXPECT_EQ(classified(row.recovery), row.recovery.runs) << row.band.name;
    EXPECT_EQ(classified(row.baseline), row.baseline.runs) << row.band.name;
  }
  const StrategyStats& all = summary.rows.front().recovery;
  EXPECT_EQ(all.runs, 300U);
  EXPECT_GT(all.no_impact, 0U);
  EXPECT_GT(all.ground_after_level, 0U);
  EXPECT_GT(all.ground_unlevelled, 0U);
  EXPECT_GT(all.never_level, 0U);
  EXPECT_GT(all.never_level_settled, 0U);
  EXPECT_LT(all.never_level_settled, all.never_level) << "some still move at the end";
}

TEST(Summary, TheGridAndEachDispersionPartitionTheSamples) {
  const std::size_t n = 400;
  const EnvelopeSummary summary = summarise(syntheticSweep(n));
  ASSERT_EQ(summary.grid.size(), 2 * kGridSpeeds * kGridIncidences);
  std::size_t grid_runs = 0;
  std::size_t grid_successes = 0;
  for (const BandRow& cell : summary.grid) {
    grid_runs += cell.recovery.runs;
    grid_successes += cell.baseline.successes;
    EXPECT_GT(cell.recovery.runs, 0U) << cell.band.name;
  }
  EXPECT_EQ(grid_runs, n);
  EXPECT_EQ(grid_successes, summary.rows.front().baseline.successes);
  // The sides split the samples too: at/above + below = all, per speed range.
  EXPECT_EQ(summary.rows[6].recovery.runs + summary.rows[8].recovery.runs +
                summary.rows[7].recovery.runs + summary.rows[9].recovery.runs,
            n);
  std::map<std::string, std::pair<std::size_t, std::size_t>> per_dimension;  // runs, successes
  for (const DispersionRow& row : summary.dispersions) {
    per_dimension[row.bin.dimension].first += row.recovery.runs;
    per_dimension[row.bin.dimension].second += row.recovery.successes;
    EXPECT_EQ(row.recovery.runs, row.baseline.runs);
  }
  EXPECT_EQ(per_dimension.size(), 6U);
  for (const auto& [dimension, counts] : per_dimension) {
    EXPECT_EQ(counts.first, n) << dimension;
    EXPECT_EQ(counts.second, summary.rows.front().recovery.successes) << dimension;
  }
  const std::string text = formatText(summary);
  EXPECT_NE(text.find("hits below the CG"), std::string::npos);
  EXPECT_NE(text.find("weak motor thrust"), std::string::npos);
  EXPECT_NE(formatMarkdown(summary).find("| hit height above CG cm |"), std::string::npos);
}

TEST(Summary, BandsSplitBySpeedAndIncidence) {
  const std::vector<Band> bands = standardBands();
  ASSERT_EQ(bands.size(), 10U);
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
  // The side of the CG: at its height counts as at/above.
  s.hit_height_m = 0.0;
  EXPECT_TRUE(bands[6].contains(s));
  EXPECT_FALSE(bands[8].contains(s));
  s.hit_height_m = -0.01;
  EXPECT_FALSE(bands[6].contains(s));
  EXPECT_TRUE(bands[8].contains(s));
  s.speed_m_s = 3.5;
  EXPECT_TRUE(bands[5].contains(s));
  EXPECT_TRUE(bands[9].contains(s));
}

}  // namespace
}  // namespace qrecover::montecarlo
