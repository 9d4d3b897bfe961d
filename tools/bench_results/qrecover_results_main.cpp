// qrecover-results: records one figure into a results file, for benchmarks
// driven from the shell (cyclictest, hackbench, ...), and shows the file.
//
//   qrecover-results record [--file F] --benchmark B --figure X --unit U --value V
//   qrecover-results show [--file F]
//   qrecover-results import-gbench [--file F] --json G [--benchmark B]
//   qrecover-results import-ddsperf [--file F] --output O [--benchmark B] [--prefix P]
//
// import-gbench records each benchmark of Google Benchmark's JSON output G as <name>_ns (wall
// time per iteration) and <name>_cpu_ns (the thread's CPU time: less what other processes took);
// import-ddsperf records ddsperf ping's output O as <prefix>min_us, median_us, p99_us, max_us,
// mean_us, roundtrips (ExternalBenchOutput.hpp).

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "tools/bench_results/BuildPaths.hpp"
#include "tools/bench_results/ExternalBenchOutput.hpp"
#include "tools/bench_results/ResultsFile.hpp"
#include "tools/bench_results/ResultsTable.hpp"

namespace {

using qrecover::bench::ResultsFile;

constexpr int kUsageError = 2;

void printUsage(std::ostream& out) {
  out << "usage:\n"
         "  qrecover-results record [--file F] --benchmark B --figure X --unit U --value V\n"
         "  qrecover-results show [--file F]\n"
         "  qrecover-results import-gbench [--file F] --json G [--benchmark B]\n"
         "  qrecover-results import-ddsperf [--file F] --output O [--benchmark B] [--prefix P]\n"
         "F defaults to "
      << qrecover::bench::defaultResultsPath().string()
      << ".\n"
         "A result is keyed by (benchmark, figure): recording it again replaces it.\n";
}

struct UsageError {
  std::string message;
};

// "--name value" or "--name=value" pairs; each allowed name at most once.
std::map<std::string, std::string> parseOptions(const std::vector<std::string>& args,
                                                const std::vector<std::string>& allowed) {
  std::map<std::string, std::string> options;
  for (std::size_t i = 0; i < args.size(); ++i) {
    std::string name = args[i];
    std::optional<std::string> value;
    if (name.rfind("--", 0) != 0) {
      throw UsageError{"unexpected argument '" + name + "'"};
    }
    name.erase(0, 2);
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name.erase(eq);
    }
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      throw UsageError{"unknown option --" + name};
    }
    if (!value) {
      if (i + 1 == args.size()) {
        throw UsageError{"--" + name + " needs a value"};
      }
      value = args[++i];
    }
    if (!options.emplace(name, *value).second) {
      throw UsageError{"--" + name + " given twice"};
    }
  }
  return options;
}

std::string required(const std::map<std::string, std::string>& options, const std::string& name) {
  const auto found = options.find(name);
  if (found == options.end() || found->second.empty()) {
    throw UsageError{"needs --" + name};
  }
  return found->second;
}

double parseValue(const std::string& text) {
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
    throw UsageError{"--value '" + text + "' is not a finite number"};
  }
  return value;
}

std::string filePath(const std::map<std::string, std::string>& options) {
  const auto found = options.find("file");
  return found != options.end() ? found->second : qrecover::bench::defaultResultsPath().string();
}

int record(const std::vector<std::string>& args) {
  const auto options = parseOptions(args, {"file", "benchmark", "figure", "unit", "value"});
  const std::string benchmark = required(options, "benchmark");
  const std::string figure = required(options, "figure");
  const std::string unit = required(options, "unit");
  const double value = parseValue(required(options, "value"));

  ResultsFile results = ResultsFile::open(filePath(options));
  results.record(benchmark, figure, unit, value);
  results.save();
  std::cout << "recorded " << benchmark << " " << figure << " = "
            << qrecover::bench::formatValue(value) << " " << unit << " in "
            << results.path().string() << "\n";
  return EXIT_SUCCESS;
}

std::string readWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot read " + path);
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string optional(const std::map<std::string, std::string>& options, const std::string& name,
                     const std::string& fallback) {
  const auto found = options.find(name);
  return found != options.end() ? found->second : fallback;
}

int importGbench(const std::vector<std::string>& args) {
  const auto options = parseOptions(args, {"file", "json", "benchmark"});
  const std::string json = required(options, "json");
  const std::string benchmark = optional(options, "benchmark", "gbench_pure_steps");
  const auto figures = qrecover::bench::parseGbenchJson(readWhole(json), json);
  ResultsFile results = ResultsFile::open(filePath(options));
  for (const auto& figure : figures) {
    const double ns = std::round(figure.real_ns * 10.0) / 10.0;
    const double cpu_ns = std::round(figure.cpu_ns * 10.0) / 10.0;
    results.record(benchmark, figure.name + "_ns", "ns", ns);
    results.record(benchmark, figure.name + "_cpu_ns", "ns", cpu_ns);
    std::cout << benchmark << " " << figure.name << "_ns = " << qrecover::bench::formatValue(ns)
              << " ns, cpu " << qrecover::bench::formatValue(cpu_ns) << " ns (" << figure.iterations
              << " iterations)\n";
  }
  results.save();
  return EXIT_SUCCESS;
}

int importDdsperf(const std::vector<std::string>& args) {
  const auto options = parseOptions(args, {"file", "output", "benchmark", "prefix"});
  const std::string output = required(options, "output");
  const std::string benchmark = optional(options, "benchmark", "dds_latency");
  const std::string prefix = optional(options, "prefix", "ddsperf_ping_");
  const auto p = qrecover::bench::parseDdsperfPing(readWhole(output), output);
  ResultsFile results = ResultsFile::open(filePath(options));
  auto round = [](double us) { return std::round(us * 10.0) / 10.0; };
  const std::vector<std::pair<std::string, double>> figures = {{"min_us", round(p.min_us)},
                                                               {"median_us", round(p.median_us)},
                                                               {"p99_us", round(p.p99_us)},
                                                               {"max_us", round(p.max_us)},
                                                               {"mean_us", round(p.mean_us)}};
  for (const auto& [name, value] : figures) {
    results.record(benchmark, prefix + name, "us", value);
    std::cout << benchmark << " " << prefix << name << " = " << qrecover::bench::formatValue(value)
              << " us\n";
  }
  results.record(benchmark, prefix + "roundtrips", "roundtrips", static_cast<double>(p.count));
  results.save();
  return EXIT_SUCCESS;
}

int show(const std::vector<std::string>& args) {
  const auto options = parseOptions(args, {"file"});
  // Showing needs no run context; skip probing git and the machine.
  const ResultsFile results = ResultsFile::open(filePath(options), {});
  const auto all = results.results();
  if (all.empty()) {
    std::cout << "no results in " << results.path().string() << "\n";
    return EXIT_SUCCESS;
  }
  std::cout << qrecover::bench::formatResultsTable(all);
  return EXIT_SUCCESS;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    printUsage(std::cerr);
    return kUsageError;
  }
  const std::string& command = args.front();
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  try {
    if (command == "record") {
      return record(rest);
    }
    if (command == "show") {
      return show(rest);
    }
    if (command == "import-gbench") {
      return importGbench(rest);
    }
    if (command == "import-ddsperf") {
      return importDdsperf(rest);
    }
    if (command == "--help" || command == "-h" || command == "help") {
      printUsage(std::cout);
      return EXIT_SUCCESS;
    }
    throw UsageError{"unknown command '" + command + "'"};
  } catch (const UsageError& error) {
    std::cerr << "qrecover-results: " << error.message << "\n";
    printUsage(std::cerr);
    return kUsageError;
  } catch (const std::exception& error) {
    std::cerr << "qrecover-results: " << error.what() << "\n";
    return EXIT_FAILURE;
  }
}
