#include "daemon/core/RecoveryGuard.hpp"

#include "config/BoundedFile.hpp"
#include "control/from_config/ControllerFromConfig.hpp"

namespace qrecover::daemon {

std::filesystem::path guardTablePath(const config::Config& config,
                                     const std::filesystem::path& config_file) {
  const std::filesystem::path table(config.reachability.guard_table);
  return table.is_absolute() ? table : config_file.parent_path() / table;
}

RecoveryGuardLoad loadRecoveryGuard(const config::Config& config,
                                    const std::filesystem::path& config_file) {
  RecoveryGuardLoad load;
  const std::filesystem::path path = guardTablePath(config, config_file);
  std::string error;
  const std::optional<std::string> bytes =
      config::readBoundedRegularFile(path, kMaxGuardTableBytes, error);
  if (!bytes) {
    load.error = "guard table " + path.string() + ": " + error;
    return load;
  }
  const auto* first = reinterpret_cast<const std::byte*>(bytes->data());
  const std::vector<control::GuardParameter> expected = control::recoveryGuardParameters(config);
  auto table = control::GuardTable::parse(std::span<const std::byte>(first, bytes->size()),
                                          expected, path.string(), &load.error);
  if (table) {
    load.table = std::make_unique<control::GuardTable>(std::move(*table));
  }
  return load;
}

StartGuardLoad loadStartGuard(const config::Config& config,
                              const std::filesystem::path& config_file) {
  if (!config.recovery.enabled) {
    return {};  // the baseline flies without a table
  }
  RecoveryGuardLoad load = loadRecoveryGuard(config, config_file);
  if (!load.table) {
    return {.table = nullptr,
            .error = config_file.string() + ": reachability.guard_table = \"" +
                     config.reachability.guard_table + "\": " + load.error};
  }
  return {.table = std::move(load.table), .error = {}};
}

}  // namespace qrecover::daemon
