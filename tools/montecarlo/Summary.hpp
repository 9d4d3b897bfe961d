#pragma once
// The envelope's figures: per strategy (recovery, baseline) and band (speed, incidence, the hit
// at or above the CG or below it), and per dispersion bin (the weak motor's thrust, which motor,
// the mass error, the CG offset, the hit height), the success rate
// (recovered: back in the target set without touching the ground), the median and 95th
// percentile time from the impact to the target set (over the successful runs), the median and
// 95th percentile altitude lost (over every run that hit the wall), the crash rate, and every
// failure in one class (the ground touched after levelling, the ground touched before levelling,
// never in the target set, the wall never touched); the free-air runs' false-alarm rate.
// Percentiles interpolate linearly between order statistics (numpy's default), so the median of an
// even count is the mean of the middle two.
#include <cstddef>
#include <string>
#include <vector>

#include "tools/montecarlo/Sweep.hpp"

namespace qrecover::montecarlo {

/// Where the wall meets the vehicle against its CG: at or above it (hit_height_m >= 0) or below.
enum class HitSide { kAny, kAtOrAbove, kBelow };

/// A subset of the samples by impact speed, incidence and hit side.
struct Band {
  std::string name;
  double min_speed_m_s = 0.0;       ///< exclusive, except the first band's 0
  double max_speed_m_s = 1e9;       ///< inclusive
  double max_incidence_deg = 90.0;  ///< |incidence| <= this, inclusive
  double min_incidence_deg = 0.0;   ///< |incidence| > this (0: inclusive)
  HitSide side = HitSide::kAny;
  [[nodiscard]] bool contains(const EnvelopeSample& s) const;
};

/// 0: all; 1-3: <= 1, 1-2, 2-3 m/s; 4: <= 2 m/s and <= 30 deg (the nominal envelope's claim);
/// 5: 3-4 m/s; 6-9: 0.5-3 and 3-4 m/s at or above the CG, then below it.
std::vector<Band> standardBands();
/// Speed (<= 1, 1-2, 2-3, 3-4 m/s) x incidence (0-15, 15-30, 30-45 deg) for each side (at or
/// above the CG, then below), speed-major within a side: 24 cells.
std::vector<Band> gridBands();
inline constexpr std::size_t kGridSpeeds = 4;
inline constexpr std::size_t kGridIncidences = 3;

/// One bin of one dispersed quantity. The bins of a dimension partition every sample: the first
/// takes everything below its hi, the last everything from its lo.
struct DispersionBin {
  std::string dimension;  ///< e.g. "weak motor thrust"
  std::string name;       ///< e.g. "0.75-0.80"
  double lo = 0.0;        ///< inclusive
  double hi = 0.0;        ///< exclusive
  bool first = false;
  bool last = false;
  double (*value)(const EnvelopeSample&) = nullptr;
  [[nodiscard]] bool contains(const EnvelopeSample& s) const;
};

/// The weak motor's thrust, which motor, the mass error, the CG offset (horizontal, vertical),
/// the hit height; in that order, each dimension's bins in ascending order.
std::vector<DispersionBin> dispersionBins();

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
  // Every run that did not succeed, in exactly one class (successes + these = runs):
  std::size_t no_impact = 0;           ///< the wall never touched
  std::size_t ground_after_level = 0;  ///< levelled, then the ground (still sinking)
  std::size_t ground_unlevelled = 0;   ///< the ground before ever levelling
  std::size_t never_level = 0;         ///< never in the target set, the ground not touched
  /// ... of which settled off level at the end (rates in the target set, the tilt above it: a
  /// steady attitude error, what a controller without integral action leaves under a weak motor
  /// or an off-centre CG) rather than still moving.
  std::size_t never_level_settled = 0;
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

struct DispersionRow {
  DispersionBin bin;
  StrategyStats recovery;
  StrategyStats baseline;
};

struct EnvelopeSummary {
  std::vector<BandRow> rows;               ///< standardBands() order; rows[0] is all samples
  std::vector<BandRow> grid;               ///< gridBands() order
  std::vector<DispersionRow> dispersions;  ///< dispersionBins() order
  FreeAirStats free_air;
};

/// Linear-interpolation percentile of `values` (p in [0, 1]); -1 for none.
double percentile(std::vector<double> values, double p);

StrategyStats summarise(const std::vector<const RunOutcome*>& runs);
EnvelopeSummary summarise(const SweepResult& sweep);

/// Fixed-width tables for the terminal: the bands, the speed x incidence grid per side, the
/// dispersions, the failure classes, the free-air line.
std::string formatText(const EnvelopeSummary& summary);
/// The same as Markdown.
std::string formatMarkdown(const EnvelopeSummary& summary);

}  // namespace qrecover::montecarlo
