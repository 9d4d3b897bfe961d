#pragma once
// qrecoverd's command line. The test-only options (--test-only-*, TestFaults.hpp) exist only in
// qrecoverd-test-hooks.
#include <optional>
#include <string>

#include "realtime/TestFaults.hpp"

namespace qrecover::daemon {

struct DaemonOptions {
  enum class Mode { kRun, kCheckConfig, kHelp } mode = Mode::kRun;
  std::string config_path = "/etc/qrecover/qrecoverd.toml";
  std::string record_path;  ///< --record: every cycle record as CSV; empty = none
  TestFaults faults;        ///< zero unless a test-hooks build was given --test-only-* options
};

/// Parses argv; on a usage error returns nothing and writes why to `error`.
std::optional<DaemonOptions> parseDaemonOptions(int argc, const char* const* argv,
                                                std::string& error);

extern const char* const kDaemonUsage;

}  // namespace qrecover::daemon
