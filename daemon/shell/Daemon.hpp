#pragma once
// The whole of qrecoverd once its configuration is valid: the I/O backends,
// the loop core on a real-time thread, the telemetry thread and the command
// socket. Returns the process exit status.
#include "config/Config.hpp"
#include "daemon/shell/DaemonOptions.hpp"

namespace qrecover::daemon {

int runDaemon(const config::Config& config, const DaemonOptions& options);

}  // namespace qrecover::daemon
