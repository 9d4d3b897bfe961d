#pragma once
// The tools' command lines through CLI11, with the conventions they share: the tool's own usage
// text is its help (CLI11's --help and -h only ask for it), and a bad command line comes back as
// CLI11's one-line message, which names the option, for the tool to print before exiting with 2.
#include <CLI/CLI.hpp>  // the whole of it: App alone leaves its formatter and config undefined
#include <optional>
#include <string>
#include <vector>

namespace qrecover::cli {

enum class Outcome {
  kRun,   ///< the command line is valid: the options are set
  kHelp,  ///< --help or -h: print the usage and exit 0
  kBad,   ///< refused: print `error` and the usage, exit 2
};

struct Parsed {
  Outcome outcome = Outcome::kRun;
  std::string error;  ///< why it was refused, naming the option
};

/// Parses `args` (without the program's name, in order) into `app`'s options.
[[nodiscard]] Parsed parse(CLI::App& app, std::vector<std::string> args);
[[nodiscard]] Parsed parse(CLI::App& app, int argc, const char* const* argv);

/// What the tool does after `parsed`: nothing (it runs on), or exit with the status returned after
/// printing `usage` to stdout (help, 0) or "TOOL: error" and `usage` to stderr (refused, 2).
[[nodiscard]] std::optional<int> stopStatus(const Parsed& parsed, const char* tool,
                                            const std::string& usage);

/// A tool's main after its own set-up: `run(options)`, unless `parse(argc, argv, options)` says
/// to stop (help, a refused command line) with the exit status it returns.
template <class Options, class Run>
int parseThenRun(int argc, char** argv, std::optional<int> (*parse)(int, char**, Options&),
                 Run run) {
  Options options;
  const std::optional<int> status = parse(argc, argv, options);
  return status ? *status : run(options);
}

/// Refuses text that is not a finite number in [lo, hi], saying so ("61 is not a number in
/// [0, 60]"); CLI11 puts the option's name in front.
[[nodiscard]] CLI::Validator within(double lo, double hi);
/// Refuses text that is not a finite number in (lo, hi].
[[nodiscard]] CLI::Validator aboveUpTo(double lo, double hi);
/// Refuses text that is not a finite number.
[[nodiscard]] CLI::Validator finite();
/// Refuses text that is not a finite number >= lo.
[[nodiscard]] CLI::Validator atLeast(double lo);

}  // namespace qrecover::cli
