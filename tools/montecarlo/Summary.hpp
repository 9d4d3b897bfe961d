#pragma once
// The envelope's figures: per strategy (recovery, baseline) and speed band, the success rate
// (recovered: back in the target set without touching the ground), the median and 95th
// percentile time from the impact to the target set (over the successful runs), the median and
// 95th percentile altitude lost (over every run that hit the wall), the crash rate; the
// free-air runs' false-alarm rate. Percentiles interpolate linearly between order statistics
// (numpy's default), so the median of an even count is the mean of the middle two.
#include <cstddef>
#include <string>
#include <vector>

#include "tools/montecarlo/Sweep.hpp"

namespace qrecover::montecarlo {

/// A subset of the samples by impact speed and incidence.
struct Band {
  std::string name;
  double min_speed_m_s = 0.0;       ///< exclusive, except the first band's 0
  double max_speed_m_s = 1e9;       ///< inclusive
  double max_incidence_deg = 90.0;  ///< |incidence| <= this, inclusive
  [[nodiscard]] bool contains(const EnvelopeSample& s) const;
};

/// all; <= 1, 1-2, 2-3 m/s; and the envelope claim: <= 2 m/s and <= 30 deg.
std::vector<Band> standardBands();

struct StrategyStats {
  std::size_t runs = 0;
  std::size_t impacts = 0;  ///< runs that touched the wall
  std::size_t successes = 0;
  std::size_t crashes = 0;
  std::size_t levelled = 0;     ///< reached the target set, whether or not the ground came later
  double success_rate = 0.0;    ///< successes / runs [1]
  double crash_rate = 0.0;      ///< crashes / runs [1]
  double levelled_rate = 0.0;   ///< levelled / runs [1]
  double time_median_s = -1.0;  ///< -1: no success
  double time_p95_s = -1.0;
  double altitude_lost_median_m = 0.0;
  double altitude_lost_p95_m = 0.0;
  std::size_t early_alarms = 0;  ///< COLLISION before the impact (strategy only)
  std::size_t detected = 0;      ///< impacts the automaton entered COLLISION for
  double detection_delay_p95_s = -1.0;
  double detection_delay_max_s = -1.0;
};

struct BandRow {
  Band band;
  StrategyStats recovery;
  StrategyStats baseline;
  std::size_t recovery_only = 0;  ///< samples only the strategy recovered
  std::size_t baseline_only = 0;  ///< samples only the baseline recovered
};

struct FreeAirStats {
  std::size_t runs = 0;
  std::size_t runs_with_false_alarm = 0;
  std::size_t false_alarms = 0;
  std::size_t collision_events = 0;
  double false_alarm_rate = 0.0;        ///< runs with a false alarm / runs [1]
  double peak_residual_max_m_s2 = 0.0;  ///< the detector's largest residual, all runs
  double peak_rate_max_deg_s = 0.0;     ///< the fastest rotation flown
};

struct EnvelopeSummary {
  std::vector<BandRow> rows;  ///< standardBands() order; rows[0] is all samples
  FreeAirStats free_air;
};

/// Linear-interpolation percentile of `values` (p in [0, 1]); -1 for none.
double percentile(std::vector<double> values, double p);

StrategyStats summarise(const std::vector<const RunOutcome*>& runs);
EnvelopeSummary summarise(const SweepResult& sweep);

/// A fixed-width table for the terminal.
std::string formatText(const EnvelopeSummary& summary);
/// The same as Markdown (a table per strategy and band, the free-air line below it).
std::string formatMarkdown(const EnvelopeSummary& summary);

}  // namespace qrecover::montecarlo
