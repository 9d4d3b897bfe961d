// qrecover-reach-bench: the solver on two ToolboxLS examples set up as ToolboxLS sets them up
// (Problems.hpp), recorded in bench/results.json:
//
//   reach_double_integrator_ttr   [-1,1]^2, 101^2, |u| <= 1, disc r = 0.2, tube to t = 2
//   reach_air3d                   51 x 40 x 50, cylinder r = 5, speeds 5, turn rates 1, t = 2.8
//
// both WENO5 + TVD RK3, CFL 0.75, global Lax-Friedrichs, single precision, as many threads as
// CPUs (2 on the reference machine). Figures per problem: wall time of the solve (median of
// the runs), time steps, node updates per second (nodes x steps / time) and the speed-up over
// ToolboxLS in GNU Octave 7.3 on this machine type (11.3 s and 196 s, docs/REFERENCE.md §5).
//
//   qrecover-reach-bench [--file F] [--no-record] [--runs N] [--threads N]
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tools/bench_results/BenchSupport.hpp"
#include "tools/bench_results/BuildPaths.hpp"
#include "tools/bench_results/OtherWorkMeter.hpp"
#include "tools/bench_results/ResultsFile.hpp"
#include "tools/cli/CommandLine.hpp"
#include "tools/reach/Problems.hpp"
#include "tools/reach/Solver.hpp"

namespace {

using namespace qrecover::reach;
using Clock = std::chrono::steady_clock;

struct Options {
  std::string file = qrecover::bench::defaultResultsPath().string();
  bool record = true;
  int runs = 5;
  std::size_t threads = std::max(1U, std::thread::hardware_concurrency());
};

struct Figures {
  std::string benchmark;
  double seconds = 0.0;
  double cpuSeconds = 0.0;
  std::size_t steps = 0;
  double nodeUpdatesPerSecond = 0.0;
  double reference = 0.0;
};

template <class Make>
Figures measure(const char* benchmark, double reference, const Options& options, Make make) {
  std::vector<double> times;
  std::vector<double> cpu;
  Figures f;
  f.benchmark = benchmark;
  f.reference = reference;
  for (int run = 0; run <= options.runs; ++run) {
    ProblemSetup<float> setup = make();
    setup.options.threads = options.threads;
    const double cpuStart = qrecover::bench::processCpuSeconds();
    const qrecover::bench::OtherWorkMeter otherWork;
    const auto start = Clock::now();
    const Solution<float> solution = solve(setup.problem, setup.options);
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const double used = qrecover::bench::processCpuSeconds() - cpuStart;
    const double others = otherWork.others();
    // /proc/stat counts in 10 ms ticks: below 20 ms the difference is rounding.
    if (others > std::max(0.05 * seconds, 0.02)) {
      std::fprintf(stderr,
                   "warning: %s run %d: other processes used %.2f CPU-s during this %.2f s "
                   "solve; the figures are low and noisy\n",
                   benchmark, run, others, seconds);
    }
    f.steps = solution.steps;
    if (run == 0) {
      std::printf(
          "%s: %zu nodes, memory estimate %.2f MiB, warm-up %.3f s\n", benchmark,
          setup.grid->totalNodes(),
          static_cast<double>(memoryEstimateBytes<float>(*setup.grid, setup.options, false)) /
              (1024.0 * 1024.0),
          seconds);
      continue;  // warm-up: page faults, CPU frequency
    }
    times.push_back(seconds);
    cpu.push_back(used);
    f.nodeUpdatesPerSecond = static_cast<double>(setup.grid->totalNodes() * solution.steps);
  }
  std::sort(times.begin(), times.end());
  std::sort(cpu.begin(), cpu.end());
  f.seconds = times[times.size() / 2];
  f.cpuSeconds = cpu[cpu.size() / 2];
  f.nodeUpdatesPerSecond /= f.seconds;
  std::printf(
      "%s: %zu steps, median %.4f s (min %.4f, CPU %.3f s), %.3g node updates/s, "
      "%.0fx faster than ToolboxLS (%.1f s)\n",
      benchmark, f.steps, f.seconds, times.front(), f.cpuSeconds, f.nodeUpdatesPerSecond,
      reference / f.seconds, reference);
  return f;
}

const char* const kUsage =
    "usage: qrecover-reach-bench [--file F] [--no-record] [--runs N] [--threads N]\n";

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, Options& options) {
  using qrecover::cli::within;
  CLI::App app{"qrecover-reach-bench"};
  app.add_option("--file", options.file);
  app.add_flag("!--no-record", options.record);
  app.add_option("--runs", options.runs)->check(within(1, 256));
  app.add_option("--threads", options.threads)->check(within(1, 256));
  return qrecover::cli::stopStatus(qrecover::cli::parse(app, argc, argv), "qrecover-reach-bench",
                                   kUsage);
}

int run(Options& options) {
  std::printf("%zu thread(s), float, WENO5 + TVD RK3, CFL 0.75, global Lax-Friedrichs\n",
              options.threads);
  std::vector<Figures> figures;
  try {
    figures.push_back(measure("reach_double_integrator_ttr", 11.3, options,
                              [] { return doubleIntegratorTtr<float>(); }));
    figures.push_back(measure("reach_air3d", 196.0, options, [] { return air3d<float>(); }));
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qrecover-reach-bench: %s\n", error.what());
    return EXIT_FAILURE;
  }
  if (!options.record) {
    return EXIT_SUCCESS;
  }
  if (const char* why = qrecover::bench::unrepresentativeBuild()) {
    std::fprintf(stderr, "not recorded: this is %s\n", why);
    return EXIT_SUCCESS;
  }
  try {
    auto results = qrecover::bench::ResultsFile::open(options.file);
    for (const Figures& f : figures) {
      // Rounded: more digits than the run-to-run spread would be noise in diffs.
      results.record(f.benchmark, "solve_time", "s", std::round(f.seconds * 1e4) / 1e4);
      results.record(f.benchmark, "time_steps", "steps", static_cast<double>(f.steps));
      results.record(f.benchmark, "node_updates_per_s", "nodes/s",
                     std::round(f.nodeUpdatesPerSecond / 1e4) * 1e4);
      results.record(f.benchmark, "speedup_vs_toolboxls_octave", "x",
                     std::round(f.reference / f.seconds * 10.0) / 10.0);
      results.record(f.benchmark, "threads", "threads", static_cast<double>(options.threads));
    }
    results.save();
    std::printf("recorded in %s (revision %s)\n", results.path().c_str(),
                results.context().gitRevision.c_str());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qrecover-reach-bench: %s\n", error.what());
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  return qrecover::cli::parseThenRun(argc, argv, parseCommandLine, run);
}
