#include "tools/qrecoverctl/CtlArgs.hpp"

#include <algorithm>

#include "tools/cli/CommandLine.hpp"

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

CLI::Validator socketPath() {
  return CLI::Validator(
      [](const std::string& path) -> std::string {
        if (!path.empty() && path.size() <= kMaxSocketPath) {
          return {};
        }
        return "needs a path of 1.." + std::to_string(kMaxSocketPath) + " characters";
      },
      "PATH");
}

Action commandAction(const std::string& word) {
  if (word == "status") {
    return Action::kStatus;
  }
  if (word == "arm") {
    return Action::kArm;
  }
  if (word == "disarm") {
    return Action::kDisarm;
  }
  return word == "kill" ? Action::kKill : Action::kSetpointStream;
}

// The setpoint stream's options, checked against their ranges.
struct StreamOptions {
  CLI::Option* thrust;
  CLI::Option* duration;
  std::vector<const CLI::Option*> all;

  [[nodiscard]] bool anyGiven() const {
    return std::any_of(all.begin(), all.end(), [](const CLI::Option* o) { return o->count() > 0; });
  }
};

StreamOptions addStreamOptions(CLI::App& app, CtlArgs& args) {
  using cli::within;
  StreamOptions stream{};
  stream.all = {app.add_option("--roll", args.roll_deg)->check(within(-180.0, 180.0)),
                app.add_option("--pitch", args.pitch_deg)->check(within(-90.0, 90.0)),
                app.add_option("--yaw", args.yaw_deg)->check(within(-180.0, 180.0)),
                app.add_option("--rate", args.rate_hz)->check(within(1.0, 1000.0))};
  stream.thrust = app.add_option("--thrust", args.thrust)->check(within(0.0, 1.0));
  stream.duration = app.add_option("--duration", args.duration_s)->check(cli::aboveUpTo(0, 3600));
  stream.all.push_back(stream.thrust);
  stream.all.push_back(stream.duration);
  return stream;
}

// The rules between the command and the stream's options, once each word parsed.
std::string combinationError(CtlArgs& args, const std::string& command, bool stdin_input,
                             const StreamOptions& stream) {
  if (command.empty()) {
    return "no command given";
  }
  args.action = commandAction(command);
  const bool is_setpoint = args.action == Action::kSetpointStream;
  if (!is_setpoint && (stdin_input || stream.anyGiven())) {
    return "setpoint options are only for the setpoint command";
  }
  if (is_setpoint && stdin_input) {
    args.action = Action::kSetpointStdin;
    return stream.anyGiven()
               ? "setpoint --stdin takes no --roll/--pitch/--yaw/--thrust/--rate/--duration"
               : "";
  }
  if (is_setpoint && (stream.thrust->count() == 0 || stream.duration->count() == 0)) {
    return "setpoint needs --thrust and --duration (or --stdin)";
  }
  return {};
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
  std::string command;
  bool stdin_input = false;
  CLI::App app{"qrecoverctl"};
  app.add_option("--socket", args.socket_path)->check(socketPath());
  app.add_option("COMMAND", command)
      ->check(CLI::IsMember({"status", "arm", "disarm", "kill", "setpoint"}));
  app.add_flag("--stdin", stdin_input);
  const StreamOptions stream = addStreamOptions(app, args);
  const cli::Parsed result = cli::parse(app, words);
  if (result.outcome == cli::Outcome::kHelp) {
    args.action = Action::kHelp;
    return parsed;
  }
  parsed.error = result.outcome == cli::Outcome::kBad
                     ? result.error
                     : combinationError(args, command, stdin_input, stream);
  return parsed;
}

}  // namespace qrecover::ctl
