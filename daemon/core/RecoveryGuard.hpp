#pragma once
// The recovery guard as the config defines it: the per-axis closed-loop model the capture set is
// computed for (qrecover-reach, tools/reach/RecoveryProblems.hpp), the parameters a guard table
// must carry to be used with this config, and the loader qrecoverd and the in-process simulation
// call at start (docs/REACHABILITY.md).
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

/// One tilt axis under the recovery controller, in SI units (rad, s), as the loop core runs it.
struct RecoveryAxisModel {
  double attitude_gain_1_s = 0.0;         ///< k of eq. 15, recovery profile [1/s]
  double rate_gain_1_s = 0.0;             ///< k_r of eq. 17 [1/s]
  double rate_limit_rad_s = 0.0;          ///< recovery rate limit [rad/s]
  double accel_limit_rad_s2 = 0.0;        ///< roll/pitch torque limit over J [rad/s^2]
  double torque_error = 0.0;              ///< relative torque error bound [-]
  double disturbance_accel_rad_s2 = 0.0;  ///< torque disturbance bound over J [rad/s^2]
  double hysteresis_tilt_rad = 0.0;       ///< tilt above which the controller's way is held [rad]
  double coast_s = 0.0;          ///< the motor lag: the guard evaluates the set this much later [s]
  double target_tilt_rad = 0.0;  ///< recovery target set, tilt half width [rad]
  double target_rate_rad_s = 0.0;  ///< recovery target set, rate half width [rad/s]
  double horizon_s = 0.0;          ///< target reached within this, coast included [s]
  int tilt_nodes = 0;
  int rate_nodes = 0;
  double rate_max_rad_s = 0.0;  ///< the grid's rate axis is [-this, this] [rad/s]

  bool operator==(const RecoveryAxisModel&) const = default;
};

/// The model of axis 0 (roll) or 1 (pitch) for this config.
RecoveryAxisModel recoveryAxisModel(const config::Config& config, int axis);

/// The names and values a recovery guard table records and the loader compares: the gains and
/// airframe values of both axes' models (config key names where there is one) and the
/// [reachability] section.
std::vector<control::GuardParameter> recoveryGuardParameters(const config::Config& config);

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

/// Reads and validates the table of `config` (guardTablePath) against recoveryGuardParameters:
/// only a regular file of at most kMaxGuardTableBytes is read.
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
