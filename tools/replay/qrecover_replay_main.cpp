// qrecover-replay [--config FILE] RECORDING...: a recording's raw IMU samples, ESC feedback,
// setpoints and commands through the daemon's loop core (estimator, detector, modes,
// controller), each cycle compared with what was flown. Exit 0: no difference; 1: differences;
// 2: not replayable (unreadable, a gap, a cycle with more inputs than a record keeps) or usage.
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "config/Config.hpp"
#include "config/ConfigReport.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "tools/cli/CommandLine.hpp"
#include "tools/replay/Recording.hpp"
#include "tools/replay/Replay.hpp"

namespace {

const char* const kUsage =
    "usage: qrecover-replay [--config FILE] RECORDING.csv...\n"
    "  RECORDING  cycle CSV files of one daemon run, in order (qrecoverd --record, or\n"
    "             qrecover-recorder's flight files); '#' lines are the recorder's header\n"
    "  --config FILE  the qrecoverd.toml the daemon ran with (default: the embedded defaults,\n"
    "                 with the guard table of /etc/qrecover/, where the package installs it)\n"
    "exit status: 0 no difference, 1 differences, 2 not replayable or usage\n";

struct ReplayOptions {
  // Without --config, only the folder of this path matters: where the package puts the table.
  std::string config_path = "/etc/qrecover/qrecoverd.toml";
  bool config_given = false;
  std::vector<std::string> files;
};

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, ReplayOptions& options) {
  CLI::App app{"qrecover-replay"};
  const CLI::Option* config = app.add_option("--config", options.config_path);
  app.add_option("RECORDING.csv", options.files)->required();
  const qrecover::cli::Parsed parsed = qrecover::cli::parse(app, argc, argv);
  options.config_given = config->count() > 0;
  return qrecover::cli::stopStatus(parsed, "qrecover-replay", kUsage);
}

int run(ReplayOptions& options) {
  qrecover::config::Config config = qrecover::config::defaults();
  const std::string& config_path = options.config_path;
  if (options.config_given) {
    const auto loaded = qrecover::config::loadFileOrReport(config_path, stderr, "qrecover-replay");
    if (!loaded) {
      return 2;
    }
    config = *loaded;
  }
  const std::vector<std::string>& files = options.files;
  qrecover::replay::Recording recording;
  for (const std::string& file : files) {
    std::string error;
    if (!qrecover::replay::readRecordingFile(file, recording, error)) {
      std::fprintf(stderr, "qrecover-replay: %s\n", error.c_str());
      return 2;
    }
  }
  qrecover::daemon::StartGuardLoad guard = qrecover::daemon::loadStartGuard(config, config_path);
  if (!guard.error.empty()) {
    std::fprintf(stderr, "qrecover-replay: %s\n", guard.error.c_str());
    return 2;
  }
  for (const std::string& line : recording.header) {
    std::printf("#%s\n", line.c_str());
  }
  const qrecover::replay::ReplayResult result =
      qrecover::replay::replay(config, guard.table.get(), recording.cycles);
  std::fputs(qrecover::replay::describe(result).c_str(), stdout);
  if (!result.stopped.empty()) {
    return 2;
  }
  return result.identical() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  return qrecover::cli::parseThenRun(argc, argv, parseCommandLine, run);
}
