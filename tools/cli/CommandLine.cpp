#include "tools/cli/CommandLine.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace qrecover::cli {
namespace {

std::string shortest(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

bool parsesAsFinite(const std::string& text, double& value) {
  char* end = nullptr;
  value = std::strtod(text.c_str(), &end);
  return !text.empty() && end != text.c_str() && *end == '\0' && std::isfinite(value);
}

CLI::Validator numberCheck(double lo, bool lo_included, double hi, const std::string& range) {
  return CLI::Validator(
      [lo, lo_included, hi, range](std::string& text) -> std::string {
        double value = 0.0;
        if (parsesAsFinite(text, value) && (value > lo || (lo_included && value == lo)) &&
            value <= hi) {
          return {};
        }
        return text + " is not a number " + range;
      },
      "NUMBER " + range);
}

}  // namespace

Parsed parse(CLI::App& app, std::vector<std::string> args) {
  std::reverse(args.begin(), args.end());  // CLI11 takes the words last first
  try {
    app.parse(args);
  } catch (const CLI::CallForHelp&) {
    return {Outcome::kHelp, {}};
  } catch (const CLI::ParseError& error) {
    return {Outcome::kBad, error.what()};
  }
  return {Outcome::kRun, {}};
}

Parsed parse(CLI::App& app, int argc, const char* const* argv) {
  return parse(app, std::vector<std::string>(argv + std::min(argc, 1), argv + argc));
}

std::optional<int> stopStatus(const Parsed& parsed, const char* tool, const std::string& usage) {
  switch (parsed.outcome) {
    case Outcome::kRun:
      return std::nullopt;
    case Outcome::kHelp:
      std::fputs(usage.c_str(), stdout);
      return 0;
    case Outcome::kBad:
      break;
  }
  std::fprintf(stderr, "%s: %s\n%s", tool, parsed.error.c_str(), usage.c_str());
  return 2;
}

CLI::Validator within(double lo, double hi) {
  return numberCheck(lo, true, hi, "in [" + shortest(lo) + ", " + shortest(hi) + "]");
}

CLI::Validator aboveUpTo(double lo, double hi) {
  return numberCheck(lo, false, hi, "in (" + shortest(lo) + ", " + shortest(hi) + "]");
}

CLI::Validator finite() {
  return CLI::Validator(
      [](const std::string& text) -> std::string {
        double value = 0.0;
        return parsesAsFinite(text, value) ? "" : text + " is not a finite number";
      },
      "NUMBER");
}

CLI::Validator atLeast(double lo) {
  return numberCheck(lo, true, std::numeric_limits<double>::max(), ">= " + shortest(lo));
}

}  // namespace qrecover::cli
