// qrecoverd: the collision-recovery flight daemon. This file only reads the
// command line and the configuration; daemon/shell/Daemon.cpp runs the rest.
#include <cstdio>
#include <optional>
#include <string>

#include "config/ConfigReport.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "daemon/shell/Daemon.hpp"
#include "daemon/shell/DaemonOptions.hpp"

int main(int argc, char** argv) {
  using qrecover::daemon::DaemonOptions;
  std::string error;
  const auto options = qrecover::daemon::parseDaemonOptions(argc, argv, error);
  if (!options) {
    std::fprintf(stderr, "qrecoverd: %s\n%s", error.c_str(), qrecover::daemon::kDaemonUsage);
    return 2;
  }
  if (options->mode == DaemonOptions::Mode::kHelp) {
    std::fputs(qrecover::daemon::kDaemonUsage, stdout);
    return 0;
  }
  // Every error is printed; nothing starts unless the whole file is valid.
  const auto config = qrecover::config::loadFileOrReport(options->config_path, stderr);
  if (!config) {
    return 1;
  }
  if (options->mode == DaemonOptions::Mode::kCheckConfig) {
    // Everything the daemon loads at start from the files, loaded the same way.
    if (const auto guard = qrecover::daemon::loadStartGuard(*config, options->config_path);
        !guard.error.empty()) {
      std::fprintf(stderr, "%s\n%s: invalid (1 error)\n", guard.error.c_str(),
                   options->config_path.c_str());
      return 1;
    }
    std::printf("%s: valid\n", options->config_path.c_str());
    return 0;
  }
  return qrecover::daemon::runDaemon(*config, *options);
}
