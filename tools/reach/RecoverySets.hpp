#pragma once
// The recovery guard table and the quadrotor's per-axis sets from a config (RecoveryProblems.hpp,
// docs/REACHABILITY.md): what `qrecover-reach --config FILE --recovery-sets` computes, writes and
// plots.
#include <cstddef>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "config/Config.hpp"
#include "control/from_config/ControllerFromConfig.hpp"
#include "tools/reach/Grid.hpp"
#include "tools/reach/Png.hpp"
#include "tools/reach/RecoveryProblems.hpp"

namespace qrecover::reach {

struct RecoverySets {
  std::unique_ptr<Grid> grid;     ///< tilt [rad] periodic x rate [rad/s]
  std::vector<float> capture;     ///< V of the recovery capture set (horizon - coast)
  std::vector<float> guard;       ///< the table: V after the coast
  std::vector<float> idlingBox;   ///< l of the paper's idling target set
  std::vector<float> idlingTube;  ///< V of the states that coast into it within the timeout
  std::size_t captureSteps = 0;
  double captureSeconds = 0.0;  ///< wall time of the capture solve [s]
  double idlingSeconds = 0.0;
  std::vector<std::byte> table;  ///< the guard table file
  RecoveryTarget target;
};

/// The solver's per-axis model from the loop core's (control::recoveryAxisModel).
systems::RecoveryAxisParams recoveryAxisParams(const control::RecoveryAxisModel& model);

/// Throws std::invalid_argument if roll and pitch would need different tables.
RecoverySets computeRecoverySets(const config::Config& config, std::size_t threads,
                                 bool with_idling);

/// The sets as a picture: tilt -180..180 deg left to right, rate +max..-max top to bottom;
/// capture set blue (the guard set after the coast darker), its zero level black, the recovery
/// target red, the idling target orange, the states that coast into it green outline.
RgbImage plotRecoverySets(const RecoverySets& sets, std::size_t scale);

/// The figures printed by the CLI and quoted in the docs.
std::string describeRecoverySets(const RecoverySets& sets);

}  // namespace qrecover::reach
