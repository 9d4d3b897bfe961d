#include "tools/esc_bench/EscBenchOptions.hpp"

#include <cmath>
#include <cstdlib>

#include "can/dronecan/RawCommand.hpp"
#include "tools/cli/CommandLine.hpp"

namespace qrecover::escbench {
namespace {

// The whole of `text` as a number, or nothing.
std::optional<double> number(const std::string& text) {
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

std::optional<long> integer(const std::string& text) {
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size()) {
    return std::nullopt;
  }
  return value;
}

ParsedBenchOptions fail(std::string message) {
  return {std::nullopt, std::move(message)};
}

}  // namespace

std::string escBenchUsage() {
  return "usage: qrecover-esc [--config FILE] [--interface IF] [--duration S] [--node-id N]\n"
         "                    raw C1 C2 C3 C4 | motor N PERCENT | status\n"
         "\n"
         "Bench test of the four DroneCAN ESCs (like PX4's actuator test). Props off.\n"
         "\n"
         "  raw C1 C2 C3 C4   send RawCommand with these int14 values (-8192..8191) for\n"
         "                    motors 1..4, each in the slot esc.esc_index gives it, at 400 Hz\n"
         "                    with ArmingStatus armed\n"
         "  motor N PERCENT   spin motor N (1..4) at PERCENT (0..100) of full scale, the\n"
         "                    others at zero\n"
         "  status            print every ESC's esc.Status and NodeStatus once a second;\n"
         "                    sends nothing\n"
         "\n"
         "  --config FILE     qrecoverd.toml for can.interface, esc.node_ids, esc.esc_index\n"
         "                    (default: the built-in defaults)\n"
         "  --interface IF    use IF instead of can.interface\n"
         "  --duration S      stop after S seconds (default 5, at most 60)\n"
         "  --node-id N       our DroneCAN node id (default 126; 126 and 127 are for tools)\n"
         "\n"
         "raw and motor listen for 300 ms first and refuse to run while another node sends\n"
         "RawCommand (the daemon, another bench tool); they stop the same way if one appears.\n"
         "They arm, send zeros for 100 ms (an AM32 ESC spins only after a zero command), then\n"
         "the commands; at the end, on Ctrl-C or SIGTERM, zeros for 50 ms and then DISARMED.\n"
         "\n"
         "Exit status: 0 done, 1 bad config or interface, 2 bad command line, 3 another node\n"
         "is sending RawCommand.\n";
}

ParsedBenchOptions parseEscBenchOptions(const std::vector<std::string>& args) {
  EscBenchOptions options;
  std::vector<std::string> positional;  // "-1000" is a command value: CLI11 keeps it one
  int node_id = options.node_id;
  CLI::App app{"qrecover-esc"};
  app.add_option("--config", options.config_path);
  app.add_option("--interface", options.interface);
  app.add_option("--duration", options.duration_s)->check(cli::aboveUpTo(0.0, kMaxDurationS));
  app.add_option("--node-id", node_id)->check(cli::within(1, 127));
  app.add_option("COMMAND", positional);
  const cli::Parsed parsed = cli::parse(app, args);
  if (parsed.outcome == cli::Outcome::kBad) {
    return fail(parsed.error);
  }
  options.node_id = static_cast<std::uint8_t>(node_id);
  if (parsed.outcome == cli::Outcome::kHelp) {
    options.help = true;
    return {options, ""};
  }
  if (positional.empty()) {
    return fail("no command: raw, motor or status");
  }
  const std::string& command = positional[0];
  if (command == "status") {
    if (positional.size() != 1) {
      return fail("status takes no arguments");
    }
    options.mode = BenchMode::kStatus;
  } else if (command == "raw") {
    if (positional.size() != 5) {
      return fail("raw needs four commands: raw C1 C2 C3 C4");
    }
    options.mode = BenchMode::kRaw;
    for (std::size_t motor = 0; motor < 4; ++motor) {
      const std::optional<long> value = integer(positional[motor + 1]);
      if (!value || *value < dronecan::RawCommand::kCommandMin ||
          *value > dronecan::RawCommand::kCommandMax) {
        return fail("raw command " + positional[motor + 1] + " is not an integer in -8192..8191");
      }
      options.commands[motor] = static_cast<std::int16_t>(*value);
    }
  } else if (command == "motor") {
    if (positional.size() != 3) {
      return fail("motor needs a motor and a percentage: motor N PERCENT");
    }
    options.mode = BenchMode::kMotor;
    const std::optional<long> motor = integer(positional[1]);
    if (!motor || *motor < 1 || *motor > 4) {
      return fail("motor " + positional[1] + " is not a motor number in 1..4");
    }
    const std::optional<double> percent = number(positional[2]);
    if (!percent || *percent < 0.0 || *percent > 100.0) {
      return fail("percentage " + positional[2] + " is not in 0..100");
    }
    options.commands[static_cast<std::size_t>(*motor - 1)] = static_cast<std::int16_t>(
        std::lround(*percent / 100.0 * dronecan::RawCommand::kCommandMax));
  } else {
    return fail("unknown command " + command + ": raw, motor or status");
  }
  return {options, ""};
}

}  // namespace qrecover::escbench
