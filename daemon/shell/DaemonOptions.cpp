#include "daemon/shell/DaemonOptions.hpp"

#include <charconv>
#include <string_view>

namespace qrecover::daemon {

const char* const kDaemonUsage =
    "usage: qrecoverd [--config FILE] [--record FILE]\n"
    "       qrecoverd --check-config FILE\n"
    "\n"
    "  --config FILE        run with FILE (default /etc/qrecover/qrecoverd.toml)\n"
    "  --record FILE        write every cycle record (state, IMU, attitude, commands) to\n"
    "                       FILE as CSV, from the telemetry thread\n"
    "  --check-config FILE  validate FILE; print every error with file:line:column,\n"
    "                       the key and the allowed range; exit 0 if valid, 1 if not\n"
    "  --help               this text\n"
#if QRECOVER_TEST_HOOKS
    "\n"
    "Test-only (qrecoverd-test-hooks: break the loop on purpose; never on a vehicle):\n"
    "  --test-only-stall-at-cycle N --test-only-stall-ms MS   sleep MS in cycle N\n"
    "  --test-only-burn-us US                                 busy-wait US every cycle\n"
    "  --test-only-resume-within-ms MS  resume in flight from a state file up to MS old\n"
#endif
    "\n"
    "Arm, disarm and kill with qrecoverctl over the command socket.\n";

namespace {

#if QRECOVER_TEST_HOOKS
bool parseNumber(std::string_view text, long long& value) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  return ec == std::errc() && ptr == end && value >= 0;
}

// One --test-only-* option into `faults`; false if `arg` is none of them or `value` is bad.
bool parseTestOption(std::string_view arg, std::string_view value, TestFaults& faults) {
  long long number = 0;
  if (!parseNumber(value, number)) {
    return false;
  }
  if (arg == "--test-only-stall-at-cycle") {
    faults.stall_at_cycle = static_cast<std::uint64_t>(number);
  } else if (arg == "--test-only-stall-ms") {
    faults.stall_ns = number * 1'000'000;
  } else if (arg == "--test-only-burn-us") {
    faults.burn_ns = number * 1'000;
  } else if (arg == "--test-only-resume-within-ms") {
    faults.resume_within_ns = number * 1'000'000;
  } else {
    return false;
  }
  return true;
}
#else
bool parseTestOption(std::string_view, std::string_view, TestFaults&) {
  return false;  // the flight binary knows no test option
}
#endif

}  // namespace

std::optional<DaemonOptions> parseDaemonOptions(int argc, const char* const* argv,
                                                std::string& error) {
  DaemonOptions options;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--help" || arg == "-h") {
      options.mode = DaemonOptions::Mode::kHelp;
      return options;
    }
    if (!has_value) {
      error = "unknown or incomplete option: " + std::string(arg);
      return std::nullopt;
    }
    const std::string_view value = argv[++i];
    if (arg == "--config") {
      options.config_path = value;
    } else if (arg == "--record") {
      options.record_path = value;
    } else if (arg == "--check-config") {
      options.mode = DaemonOptions::Mode::kCheckConfig;
      options.config_path = value;
    } else if (!parseTestOption(arg, value, options.faults)) {
      error = "unknown option or bad value: " + std::string(arg) + " " + std::string(value);
      return std::nullopt;
    }
  }
  return options;
}

}  // namespace qrecover::daemon
