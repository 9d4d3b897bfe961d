#pragma once
// qrecoverd's command line. The test-only flags (--test-only-*) break the loop
// on purpose for the tests of the overrun accounting and the watchdog; they
// are never read from the configuration.
#include <optional>
#include <string>

#include "daemon/shell/TestFaults.hpp"

namespace qrecover::daemon {

struct DaemonOptions {
  enum class Mode { kRun, kCheckConfig, kHelp } mode = Mode::kRun;
  std::string config_path = "/etc/qrecover/qrecoverd.toml";
  std::string record_path;  ///< --record: every cycle record as CSV; empty = none
  TestFaults faults;
  /// --test-only-resume-within-ms: how old the predecessor's flight-state file may be for an
  /// in-flight resume, and how long the resume waits for the IMU and the ESCs [ns]; 0: the
  /// shipped 1 s. For the test VM, where a restart takes seconds (software emulation).
  std::int64_t test_resume_within_ns = 0;
};

/// Parses argv; on a usage error returns nothing and writes why to `error`.
std::optional<DaemonOptions> parseDaemonOptions(int argc, const char* const* argv,
                                                std::string& error);

extern const char* const kDaemonUsage;

}  // namespace qrecover::daemon
