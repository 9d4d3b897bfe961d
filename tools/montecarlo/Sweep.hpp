#pragma once
// The Monte Carlo sweep: every drawn sample flown twice on the loop core and the plant
// (sim::runExperiment), with the recovery strategy and with the baseline, same physics; plus the
// free-air runs for the false-alarm rate. Runs are spread over std::thread workers by run index
// and gathered by index, so the result does not depend on the thread count.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "tools/montecarlo/Envelope.hpp"
#include "tools/montecarlo/FreeAirFlight.hpp"

namespace qrecover::montecarlo {

/// What one collision run measured (from sim::ExperimentResult).
struct RunOutcome {
  bool armed = false;
  bool impact = false;     ///< the wall was touched
  double impact_s = 0.0;   ///< release to the first wall contact [s]
  bool recovered = false;  ///< success: back in the target set, the ground not touched
  bool crashed = false;    ///< the ground touched after the impact
  /// Impact to the recovery target set [s], -1: never. A run can reach the target set and
  /// still crash later: level, but still sinking (the baseline has no descent arrest).
  double time_to_target_s = -1.0;
  double altitude_lost_m = 0.0;  ///< lowest point after the impact below the impact's [m]
  double peak_tilt_deg = 0.0;
  double peak_rate_deg_s = 0.0;
  int wall_contacts = 0;        ///< contact episodes with the wall after the first
  double end_tilt_deg = 0.0;    ///< truth at the end of the run
  double end_rate_deg_s = 0.0;  ///< roll/pitch rate, truth at the end of the run
  /// The strategy's automaton entered COLLISION: before the impact (a false alarm) / after it.
  bool early_alarm = false;
  bool detected = false;
  double detection_delay_s = -1.0;  ///< impact to the automaton's COLLISION [s], -1: none
  std::string modes;                ///< e.g. "NORMAL>COLLISION>IDLING>RECOVERY>NORMAL"
  bool operator==(const RunOutcome&) const = default;
};

/// One sample flown both ways.
struct SampleRuns {
  EnvelopeSample sample;
  RunOutcome recovery;
  RunOutcome baseline;
};

struct FreeAirRun {
  EnvelopeSample sample;
  FreeAirResult result;
};

/// The draws shard `index` of `count` flies: i % count == index, of both streams (Shard.hpp).
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  [[nodiscard]] bool owns(std::size_t draw) const noexcept { return draw % count == index; }
  bool operator==(const Shard&) const = default;
};

struct SweepSpec {
  std::uint64_t seed = 1;           ///< base seed of both streams
  std::size_t runs = 1000;          ///< collision samples (each flown twice)
  std::size_t free_air_runs = 200;  ///< no-collision runs (with the strategy's config)
  unsigned threads = 2;             ///< worker threads, >= 1
  EnvelopeRanges ranges;            ///< what the draws span (default: the imperfect vehicle)
  Shard shard;                      ///< the draws flown (default: all)
  /// Called after each finished run with (done, total), from the workers, serialised.
  std::function<void(std::size_t, std::size_t)> progress;
};

struct SweepResult {
  std::vector<SampleRuns> collisions;  ///< by sample index (a shard's draws only)
  std::vector<FreeAirRun> free_air;    ///< by run index (a shard's draws only)
};

/// Flies one collision sample with the strategy (recovery on) or the baseline.
RunOutcome flyCollision(const EnvelopeSample& sample, bool recovery_enabled);
/// Flies one free-air sample with the strategy's config.
FreeAirResult flyFreeAir(const EnvelopeSample& sample);

/// The whole sweep. Rethrows the first exception a run threw.
SweepResult runSweep(const SweepSpec& spec);

/// Calls job(i) for every i in [0, count) on `threads` workers (the calling thread waits).
/// Rethrows the first exception a job threw, after all workers have stopped.
void parallelFor(std::size_t count, unsigned threads, const std::function<void(std::size_t)>& job);

}  // namespace qrecover::montecarlo
