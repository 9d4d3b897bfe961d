// qrecover-loop-bench: the wake-up lateness and cycle time of qrecoverd's own real-time loop
// (RealtimeLoop<LoopCore>, SCHED_FIFO, pinned, memory locked) flying the emulated vehicle in
// process (tools/bench_results/LoopBench.hpp), with per-stage times. Prints min, median, p99,
// p99.9 and max [us] and records them in bench/results.json as loop_latency/<phase>_...
//
//   qrecover-loop-bench [--duration S] [--cpu N] [--priority P] [--telemetry-cpu N]
//                       [--config FILE] [--phase NAME] [--file F] [--no-record]
//                       [--allow-non-realtime]
//
// --phase names the conditions of the run (idle, stress_other_core, stress_same_core: what
// tools/qrecover-bench arranges around it); the defaults come from the configuration (loop.cpu,
// loop.priority, loop.telemetry_cpu; the shipped defaults without --config).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "config/ConfigLoader.hpp"
#include "tools/bench_results/BenchSupport.hpp"
#include "tools/bench_results/BuildPaths.hpp"
#include "tools/bench_results/LoopBench.hpp"
#include "tools/bench_results/ResultsFile.hpp"

namespace {

using qrecover::bench::LoopBenchOptions;
using qrecover::bench::LoopBenchReport;
using qrecover::bench::Percentiles;

constexpr const char* kBenchmark = "loop_latency";

struct Options {
  LoopBenchOptions bench;
  std::string phase = "idle";
  std::string file = qrecover::bench::defaultResultsPath().string();
  bool record = true;
};

[[noreturn]] void usage(const std::string& error) {
  std::fprintf(stderr,
               "qrecover-loop-bench: %s\n"
               "usage: qrecover-loop-bench [--duration S] [--cpu N] [--priority P] "
               "[--telemetry-cpu N] [--config FILE] [--phase NAME] [--file F] [--no-record] "
               "[--allow-non-realtime]\n",
               error.c_str());
  std::exit(2);
}

double number(const char* text, double low, double high) {
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !(value >= low && value <= high)) {
    usage(std::string("bad value ") + text);
  }
  return value;
}

Options parse(int argc, char** argv) {
  Options options;
  // The configuration first: the other flags override what it says.
  for (int i = 1; i + 1 < argc; ++i) {
    if (std::string(argv[i]) == "--config") {
      const auto loaded = qrecover::config::loadFile(argv[i + 1]);
      if (!loaded.ok()) {
        usage(std::string("cannot load the configuration ") + argv[i + 1]);
      }
      options.bench.config = *loaded.config;
    }
  }
  options.bench.priority = options.bench.config.loop.priority;
  options.bench.cpu = options.bench.config.loop.cpu;
  options.bench.telemetry_cpu = options.bench.config.loop.telemetry_cpu;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool value = i + 1 < argc;
    if (arg == "--no-record") {
      options.record = false;
    } else if (arg == "--allow-non-realtime") {
      options.bench.allow_non_realtime = true;
    } else if (arg == "--config" && value) {
      ++i;
    } else if (arg == "--duration" && value) {
      options.bench.duration_s = number(argv[++i], 0.1, 3600.0);
    } else if (arg == "--cpu" && value) {
      options.bench.cpu = static_cast<int>(number(argv[++i], -1, 4095));
    } else if (arg == "--telemetry-cpu" && value) {
      options.bench.telemetry_cpu = static_cast<int>(number(argv[++i], -1, 4095));
    } else if (arg == "--priority" && value) {
      options.bench.priority = static_cast<int>(number(argv[++i], 1, 99));
    } else if (arg == "--phase" && value) {
      options.phase = argv[++i];
    } else if (arg == "--file" && value) {
      options.file = argv[++i];
    } else {
      usage("unexpected argument " + arg);
    }
  }
  return options;
}

void printRow(const char* name, const Percentiles& p) {
  std::printf("%-22s %9.2f %9.2f %9.2f %9.2f %9.2f\n", name, p.min / 1e3, p.median / 1e3,
              p.p99 / 1e3, p.p999 / 1e3, p.max / 1e3);
}

double us(double ns) {
  return std::round(ns / 10.0) / 100.0;
}  // [us], to 10 ns

void recordAll(const Options& options, const LoopBenchReport& report) {
  auto results = qrecover::bench::ResultsFile::open(options.file);
  const std::string& phase = options.phase;
  auto five = [&](const std::string& what, const Percentiles& p) {
    results.record(kBenchmark, phase + "_" + what + "_min_us", "us", us(p.min));
    results.record(kBenchmark, phase + "_" + what + "_median_us", "us", us(p.median));
    results.record(kBenchmark, phase + "_" + what + "_p99_us", "us", us(p.p99));
    results.record(kBenchmark, phase + "_" + what + "_p99.9_us", "us", us(p.p999));
    results.record(kBenchmark, phase + "_" + what + "_max_us", "us", us(p.max));
  };
  five("lateness", report.lateness_ns);
  five("cycle", report.cycle_ns);
  for (const auto& stage : report.stages) {
    const std::string name = std::string("stage_") + stage.name;
    results.record(kBenchmark, phase + "_" + name + "_median_us", "us", us(stage.ns.median));
    results.record(kBenchmark, phase + "_" + name + "_p99_us", "us", us(stage.ns.p99));
  }
  results.record(kBenchmark, phase + "_cycles", "cycles", static_cast<double>(report.cycles));
  results.record(kBenchmark, phase + "_missed_periods", "periods",
                 static_cast<double>(report.missed_periods));
  results.record(kBenchmark, phase + "_esc_stale_events", "events",
                 static_cast<double>(report.esc_stale_events));
  results.save();
  std::printf("recorded in %s (revision %s)\n", results.path().c_str(),
              results.context().gitRevision.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  const Options options = parse(argc, argv);
  const LoopBenchReport report = qrecover::bench::runLoopBench(options.bench);
  if (!report.realtime_note.empty()) {
    std::fprintf(stderr, "qrecover-loop-bench: %s\n", report.realtime_note.c_str());
  }
  if (report.cycles == 0) {
    std::fprintf(stderr, "qrecover-loop-bench: %s\n", report.error.c_str());
    return EXIT_FAILURE;
  }
  std::printf(
      "loop bench, phase %s: %llu cycles (%.1f s after %llu warm-up) at %d Hz, CPU %d, %s, "
      "memory %s\n",
      options.phase.c_str(), static_cast<unsigned long long>(report.cycles), report.measured_s,
      static_cast<unsigned long long>(report.warmup_cycles), options.bench.config.loop.rate_hz,
      options.bench.cpu,
      report.realtime ? ("SCHED_FIFO " + std::to_string(options.bench.priority)).c_str()
                      : "NOT real-time (SCHED_OTHER)",
      report.memory_locked ? "locked" : "NOT locked");
  std::printf("%-22s %9s %9s %9s %9s %9s   [us]\n", "", "min", "median", "p99", "p99.9", "max");
  printRow("wake-up lateness", report.lateness_ns);
  printRow("cycle time", report.cycle_ns);
  for (const auto& stage : report.stages) {
    const bool outside = std::string(stage.name) == "emulator";
    const std::string name = outside ? "emulator (not in cycle)" : "  " + std::string(stage.name);
    printRow(name.c_str(), stage.ns);
  }
  std::printf(
      "late wake-ups %llu, missed periods %llu, ESC stale events %llu, overrun events %llu, "
      "records dropped %llu, armed throughout: %s\n",
      static_cast<unsigned long long>(report.late_wakeups),
      static_cast<unsigned long long>(report.missed_periods),
      static_cast<unsigned long long>(report.esc_stale_events),
      static_cast<unsigned long long>(report.overrun_events),
      static_cast<unsigned long long>(report.records_dropped),
      report.armed_throughout ? "yes" : "no");
  if (!report.ok) {
    std::fprintf(stderr, "qrecover-loop-bench: %s\n", report.error.c_str());
    return EXIT_FAILURE;
  }
  if (!options.record) {
    return EXIT_SUCCESS;
  }
  if (const char* why = qrecover::bench::unrepresentativeBuild()) {
    std::fprintf(stderr, "not recorded: this is %s\n", why);
    return EXIT_SUCCESS;
  }
  if (!report.realtime) {
    std::fprintf(stderr, "not recorded: the loop did not run at SCHED_FIFO\n");
    return EXIT_SUCCESS;
  }
  try {
    recordAll(options, report);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qrecover-loop-bench: %s\n", error.what());
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
