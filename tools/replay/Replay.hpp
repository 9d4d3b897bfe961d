#pragma once
// qrecover-replay's engine: a recording's cycles, one by one, through the daemon's LoopCore over
// replay ports (ReplayPorts.hpp), each replayed cycle compared with the recorded one field by
// field (the fields the table records/CycleFields.hpp marks compared: the core's outputs,
// within tolerances of a few float32 ulps; integers, flags and modes exactly).
#include <cstdint>
#include <string>
#include <vector>

#include "config/Config.hpp"
#include "control/FlightModes.hpp"
#include "records/Records.hpp"

namespace qrecover::replay {

struct FieldDifferences {
  std::string field;
  std::uint64_t cycles = 0;       ///< cycles where it differed
  std::uint64_t first_cycle = 0;  ///< the recording's cycle number
  double recorded = 0.0;          ///< at first_cycle
  double replayed = 0.0;
};

struct ReplayResult {
  std::uint64_t cycles_replayed = 0;
  std::uint64_t cycles_different = 0;   ///< cycles with at least one field out of tolerance
  bool started_at_daemon_start = true;  ///< false: seeded from the first record (approximate)
  /// Per field that differed, in the order of the first difference.
  std::vector<FieldDifferences> differences;
  /// Why the replay stopped before the recording's end (a gap, a cycle with more samples or
  /// commands than a record keeps); empty when it ran to the end.
  std::string stopped;
  [[nodiscard]] bool identical() const noexcept {
    return differences.empty() && stopped.empty() && cycles_replayed > 0;
  }
};

/// Replays `cycles` (consecutive, as recorded) with the daemon's settings from `config` and the
/// IDLING guard `guard` (null: recovery off or no table, as the daemon ran).
ReplayResult replay(const config::Config& config, const control::ReachabilityGuard* guard,
                    const std::vector<daemon::CycleRecord>& cycles);

/// A few lines for a person: what was replayed, the first difference, the count per field.
std::string describe(const ReplayResult& result);

}  // namespace qrecover::replay
