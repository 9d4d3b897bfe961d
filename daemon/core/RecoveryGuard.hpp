#pragma once
// The recovery guard's loader, which qrecoverd and the in-process simulation call at start: the
// table of the config, checked against the model and the parameters it must have been computed
// for (control/from_config/ControllerFromConfig.hpp; docs/REACHABILITY.md).
//
// Start-up only: loadRecoveryGuard reads the file and allocates; the loop then only evaluates the
// table (control::GuardTable::value, allocation-free).
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "config/Config.hpp"
#include "control/GuardTable.hpp"

namespace qrecover::daemon {

/// Where the table of `config` is: reachability.guard_table as is if absolute, else in the folder
/// of `config_file` (on the vehicle /etc/qrecover/, where the package puts both). A program that
/// runs the embedded defaults names the shipped config file (config/qrecoverd.toml).
std::filesystem::path guardTablePath(const config::Config& config,
                                     const std::filesystem::path& config_file);

/// The largest guard table read: 720 x 1001 nodes (the grid's limits) x 2 axes of 4-byte values
/// is 5.8 MB; anything far larger is not a table.
inline constexpr std::size_t kMaxGuardTableBytes = 64U << 20;

struct RecoveryGuardLoad {
  std::unique_ptr<control::GuardTable> table;  ///< null on failure
  std::string error;                           ///< why, naming the file and the values
};

/// Reads and validates the table of `config` (guardTablePath) against
/// control::recoveryGuardParameters: only a regular file of at most kMaxGuardTableBytes is read.
RecoveryGuardLoad loadRecoveryGuard(const config::Config& config,
                                    const std::filesystem::path& config_file);

/// What qrecoverd loads at start besides the config, and what `qrecoverd --check-config` checks
/// the same way: the guard table when recovery.enabled, no table for the baseline.
struct StartGuardLoad {
  std::unique_ptr<control::GuardTable> table;  ///< null for the baseline or on failure
  std::string error;  ///< empty on success; else names the config file, the key and the table
};
StartGuardLoad loadStartGuard(const config::Config& config,
                              const std::filesystem::path& config_file);

}  // namespace qrecover::daemon
