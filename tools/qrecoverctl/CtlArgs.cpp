#include "tools/qrecoverctl/CtlArgs.hpp"

#include <charconv>
#include <cmath>
#include <optional>
#include <string_view>

namespace qrecover::ctl {
namespace {

constexpr const char* kSynopsis =
    "usage: qrecoverctl [--socket PATH] status|arm|disarm|kill\n"
    "       qrecoverctl [--socket PATH] setpoint --thrust FRACTION --duration S\n"
    "                   [--roll DEG] [--pitch DEG] [--yaw DEG] [--rate HZ]\n"
    "       qrecoverctl [--socket PATH] setpoint --stdin\n"
    "       qrecoverctl --help\n";

constexpr const char* kDetails =
    "\n"
    "Sends one command to qrecoverd over its command socket, the only way to arm the vehicle.\n"
    "\n"
    "  status    print the vehicle's state, one key=value per line\n"
    "  arm       arm the motors; refused, with the reason, if e.g. an ESC reports no status\n"
    "  disarm    disarm; also clears a latched kill\n"
    "  kill      stop the motors at once; arming is refused until the next disarm\n"
    "  setpoint  stream attitude-and-thrust setpoints:\n"
    "              --roll DEG --pitch DEG --yaw DEG  attitude as Z-Y-X Euler angles (default 0);\n"
    "                                 roll and yaw in [-180, 180], pitch in [-90, 90];\n"
    "                                 yaw from the heading at start (no compass)\n"
    "              --thrust FRACTION  collective thrust, fraction of the motors' maximum [0, 1]\n"
    "              --rate HZ          samples per second, 1..1000 (default 50); keep it well\n"
    "                                 above 1000 / command.setpoint_timeout_ms\n"
    "              --duration S       how long to stream, (0, 3600] seconds\n"
    "            When the stream stops, the daemon's setpoint timeout puts an armed vehicle\n"
    "            into failsafe. With --stdin, sends each line of standard input as it comes\n"
    "            instead: \"W X Y Z THRUST\" (a unit quaternion, world from body) or the same\n"
    "            after \"setpoint \"; blank lines and lines starting with '#' are skipped.\n"
    "\n";

constexpr const char* kExitStatus =
    "\n"
    "Exit status: 0 ok; 1 refused or an error reply from the daemon (printed); 2 usage error;\n"
    "3 qrecoverd unreachable (no socket, connection refused, closed or silent).\n";

// sun_path holds 108 bytes with the terminating NUL.
constexpr std::size_t kMaxSocketPath = 107;

std::optional<double> number(std::string_view text) {
  double value = 0.0;
  const char* const end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (ec != std::errc{} || ptr != end || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

struct NumberOption {
  std::string_view name;
  double CtlArgs::*field;
  double min;
  double max;
  bool min_exclusive;
};

constexpr NumberOption kNumberOptions[] = {
    {"--roll", &CtlArgs::roll_deg, -180.0, 180.0, false},
    {"--pitch", &CtlArgs::pitch_deg, -90.0, 90.0, false},
    {"--yaw", &CtlArgs::yaw_deg, -180.0, 180.0, false},
    {"--thrust", &CtlArgs::thrust, 0.0, 1.0, false},
    {"--rate", &CtlArgs::rate_hz, 1.0, 1000.0, false},
    {"--duration", &CtlArgs::duration_s, 0.0, 3600.0, true},
};

std::optional<Action> commandAction(std::string_view word) {
  if (word == "status") {
    return Action::kStatus;
  }
  if (word == "arm") {
    return Action::kArm;
  }
  if (word == "disarm") {
    return Action::kDisarm;
  }
  if (word == "kill") {
    return Action::kKill;
  }
  if (word == "setpoint") {
    return Action::kSetpointStream;
  }
  return std::nullopt;
}

std::string range(const NumberOption& option) {
  std::string text = option.min_exclusive ? "(" : "[";
  return text + std::to_string(static_cast<int>(option.min)) + ", " +
         std::to_string(static_cast<int>(option.max)) + "]";
}

}  // namespace

std::string usage(const std::string& default_socket, bool full) {
  if (!full) {
    return std::string(kSynopsis) + "(qrecoverctl --help says more)\n";
  }
  return std::string(kSynopsis) + kDetails +
         "  --socket PATH  the daemon's command socket (default " + default_socket +
         ",\n                 the default command.socket_path)\n" + "  --help         this text\n" +
         kExitStatus;
}

ParsedArgs parseArgs(const std::vector<std::string>& words, const std::string& default_socket) {
  ParsedArgs parsed;
  CtlArgs& args = parsed.args;
  args.socket_path = default_socket;
  std::optional<Action> action;
  bool stdin_input = false;
  bool thrust_given = false;
  bool duration_given = false;
  bool stream_option_given = false;
  const auto fail = [&parsed](std::string error) {
    parsed.error = std::move(error);
    return parsed;
  };

  for (std::size_t i = 0; i < words.size(); ++i) {
    std::string_view word = words[i];
    if (word == "--help" || word == "-h") {
      args.action = Action::kHelp;
      parsed.error.clear();
      return parsed;
    }
    if (!word.starts_with("-")) {
      if (action) {
        return fail("one command only: '" + words[i] + "' after another");
      }
      action = commandAction(word);
      if (!action) {
        return fail("unknown command '" + words[i] + "'");
      }
      continue;
    }
    if (word == "--stdin") {
      stdin_input = true;
      continue;
    }
    // --name VALUE or --name=VALUE.
    std::string_view name = word;
    std::string value;
    if (const std::size_t eq = word.find('='); eq != std::string_view::npos) {
      name = word.substr(0, eq);
      value = std::string(word.substr(eq + 1));
    } else if (i + 1 < words.size()) {
      value = words[++i];
    } else {
      return fail(std::string(name) + " needs a value");
    }
    if (name == "--socket") {
      if (value.empty() || value.size() > kMaxSocketPath) {
        return fail("--socket needs a path of 1.." + std::to_string(kMaxSocketPath) +
                    " characters");
      }
      args.socket_path = value;
      continue;
    }
    const NumberOption* option = nullptr;
    for (const NumberOption& candidate : kNumberOptions) {
      if (name == candidate.name) {
        option = &candidate;
      }
    }
    if (option == nullptr) {
      return fail("unknown option '" + std::string(name) + "'");
    }
    const std::optional<double> v = number(value);
    if (!v || *v < option->min || *v > option->max ||
        (option->min_exclusive && *v == option->min)) {
      return fail(std::string(name) + " '" + value + "': expected a number in " + range(*option));
    }
    args.*(option->field) = *v;
    stream_option_given = true;
    thrust_given = thrust_given || name == "--thrust";
    duration_given = duration_given || name == "--duration";
  }

  if (!action) {
    return fail("no command given");
  }
  args.action = *action;
  const bool is_setpoint = *action == Action::kSetpointStream;
  if (!is_setpoint && (stdin_input || stream_option_given)) {
    return fail("setpoint options are only for the setpoint command");
  }
  if (is_setpoint && stdin_input) {
    if (stream_option_given) {
      return fail("setpoint --stdin takes no --roll/--pitch/--yaw/--thrust/--rate/--duration");
    }
    args.action = Action::kSetpointStdin;
  } else if (is_setpoint && (!thrust_given || !duration_given)) {
    return fail("setpoint needs --thrust and --duration (or --stdin)");
  }
  return parsed;
}

}  // namespace qrecover::ctl
