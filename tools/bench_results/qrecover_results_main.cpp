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

#include <cmath>
#include <cstdlib>
#include <exception>
#include <fstream>
#include <iostream>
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
#include "tools/cli/CommandLine.hpp"

namespace {

using qrecover::bench::ResultsFile;

std::string usage() {
  return "usage:\n"
         "  qrecover-results record [--file F] --benchmark B --figure X --unit U --value V\n"
         "  qrecover-results show [--file F]\n"
         "  qrecover-results import-gbench [--file F] --json G [--benchmark B]\n"
         "  qrecover-results import-ddsperf [--file F] --output O [--benchmark B] [--prefix P]\n"
         "F defaults to " +
         qrecover::bench::defaultResultsPath().string() +
         ".\n"
         "A result is keyed by (benchmark, figure): recording it again replaces it.\n";
}

// Every subcommand's options; each reads its own.
struct Arguments {
  std::string file = qrecover::bench::defaultResultsPath().string();
  std::string benchmark;
  std::string figure;
  std::string unit;
  double value = 0.0;
  std::string input;  // import-gbench --json, import-ddsperf --output
  std::string prefix = "ddsperf_ping_";
};

int record(const Arguments& a) {
  const std::string& benchmark = a.benchmark;
  const std::string& figure = a.figure;
  const std::string& unit = a.unit;
  const double value = a.value;

  ResultsFile results = ResultsFile::open(a.file);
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

int importGbench(const Arguments& a) {
  const std::string& json = a.input;
  const std::string benchmark = a.benchmark.empty() ? "gbench_pure_steps" : a.benchmark;
  const auto figures = qrecover::bench::parseGbenchJson(readWhole(json), json);
  ResultsFile results = ResultsFile::open(a.file);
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

int importDdsperf(const Arguments& a) {
  const std::string& output = a.input;
  const std::string benchmark = a.benchmark.empty() ? "dds_latency" : a.benchmark;
  const std::string& prefix = a.prefix;
  const auto p = qrecover::bench::parseDdsperfPing(readWhole(output), output);
  ResultsFile results = ResultsFile::open(a.file);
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

int show(const Arguments& a) {
  // Showing needs no run context; skip probing git and the machine.
  const ResultsFile results = ResultsFile::open(a.file, {});
  const auto all = results.results();
  if (all.empty()) {
    std::cout << "no results in " << results.path().string() << "\n";
    return EXIT_SUCCESS;
  }
  std::cout << qrecover::bench::formatResultsTable(all);
  return EXIT_SUCCESS;
}

// The subcommands, each with its options (a value checked, a required one required).
void addCommands(CLI::App& app, Arguments& a) {
  app.require_subcommand(1);
  CLI::App* record = app.add_subcommand("record");
  record->add_option("--file", a.file);
  record->add_option("--benchmark", a.benchmark)->required();
  record->add_option("--figure", a.figure)->required();
  record->add_option("--unit", a.unit)->required();
  record->add_option("--value", a.value)->required()->check(qrecover::cli::finite());
  app.add_subcommand("show")->add_option("--file", a.file);
  CLI::App* gbench = app.add_subcommand("import-gbench");
  gbench->add_option("--file", a.file);
  gbench->add_option("--json", a.input)->required();
  gbench->add_option("--benchmark", a.benchmark);
  CLI::App* ddsperf = app.add_subcommand("import-ddsperf");
  ddsperf->add_option("--file", a.file);
  ddsperf->add_option("--output", a.input)->required();
  ddsperf->add_option("--benchmark", a.benchmark);
  ddsperf->add_option("--prefix", a.prefix);
  app.add_subcommand("help");
}

int run(const CLI::App& app, const Arguments& a) {
  const std::string command = app.get_subcommands().front()->get_name();
  if (command == "record") {
    return record(a);
  }
  if (command == "show") {
    return show(a);
  }
  if (command == "import-gbench") {
    return importGbench(a);
  }
  if (command == "import-ddsperf") {
    return importDdsperf(a);
  }
  std::cout << usage();  // help
  return EXIT_SUCCESS;
}

}  // namespace

int main(int argc, char** argv) {
  Arguments arguments;
  CLI::App app{"qrecover-results"};
  addCommands(app, arguments);
  if (const std::optional<int> status = qrecover::cli::stopStatus(
          qrecover::cli::parse(app, argc, argv), "qrecover-results", usage())) {
    return *status;
  }
  try {
    return run(app, arguments);
  } catch (const std::exception& error) {
    std::cerr << "qrecover-results: " << error.what() << "\n";
    return EXIT_FAILURE;
  }
}
