// qrecover-loop-bench: the wake-up lateness and cycle time of qrecoverd's own real-time loop
// (RealtimeLoop<LoopCore>, SCHED_FIFO, pinned, memory locked) flying the emulated vehicle in
// process (tools/bench_results/LoopBench.hpp), with per-stage times. Prints min, median, p99,
// p99.9 and max [us] and records them in bench/results.json as loop_latency/<phase>_...
//
//   qrecover-loop-bench [--duration S] [--cpu N] [--priority P] [--telemetry-cpu N]
//                       [--config FILE] [--phase NAME] [--file F] [--no-record]
//                       [--allow-non-realtime] [--dds] [--dds-domain N]
//
// --dds: the telemetry thread publishes every record over Cyclone DDS (the daemon's DdsPublisher,
// dds.* of the configuration; --dds-domain overrides dds.domain_id), as qrecoverd does; without
// it the same thread drains the ring into no DDS (the telemetry-off figure).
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
               "[--allow-non-realtime] [--dds] [--dds-domain N]\n",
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
    } else if (arg == "--dds") {
      options.bench.dds = true;
    } else if (arg == "--dds-domain" && value) {
      options.bench.config.dds.domain_id = static_cast<int>(number(argv[++i], 0, 232));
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
    const std::string name = phase + "_stage_" + stage.name;
    results.record(kBenchmark, name + "_median_us", "us", us(stage.ns.median));
    results.record(kBenchmark, name + "_p99_us", "us", us(stage.ns.p99));
    results.record(kBenchmark, name + "_max_us", "us", us(stage.ns.max));
  }
  results.record(kBenchmark, phase + "_cycles", "cycles", static_cast<double>(report.cycles));
  results.record(kBenchmark, phase + "_missed_periods", "periods",
                 static_cast<double>(report.missed_periods));
  results.record(kBenchmark, phase + "_esc_stale_events", "events",
                 static_cast<double>(report.esc_stale_events));
  results.record(kBenchmark, phase + "_esc_timeouts", "timeouts",
                 static_cast<double>(report.esc_timeouts));
  results.record(kBenchmark, phase + "_records_dropped", "records",
                 static_cast<double>(report.records_dropped));
  if (report.dds) {
    results.record(kBenchmark, phase + "_dds_state_samples", "samples",
                   static_cast<double>(report.dds_figures.state_samples_written));
    results.record(kBenchmark, phase + "_dds_write_failures", "writes",
                   static_cast<double>(report.dds_figures.write_failures));
  }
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
    using qrecover::bench::StageKind;
    const std::string name = stage.kind == StageKind::kEmulator ? "emulator (not in cycle)"
                             : stage.kind == StageKind::kIo     ? "  I/O " + std::string(stage.name)
                                                                : "  " + std::string(stage.name);
    printRow(name.c_str(), stage.ns);
  }
  std::printf(
      "late wake-ups %llu, missed periods %llu, ESC stale events %llu, ESC timeouts %llu, "
      "overrun events %llu, records dropped %llu, armed throughout: %s\n",
      static_cast<unsigned long long>(report.late_wakeups),
      static_cast<unsigned long long>(report.missed_periods),
      static_cast<unsigned long long>(report.esc_stale_events),
      static_cast<unsigned long long>(report.esc_timeouts),
      static_cast<unsigned long long>(report.overrun_events),
      static_cast<unsigned long long>(report.records_dropped),
      report.armed_throughout ? "yes" : "no");
  if (report.dds) {
    std::printf(
        "telemetry: DDS on (domain %d, interface \"%s\"): %llu state samples written, "
        "%llu unread (no reader), %llu events, %llu write failures\n",
        options.bench.config.dds.domain_id, options.bench.config.dds.interface.c_str(),
        static_cast<unsigned long long>(report.dds_figures.state_samples_written),
        static_cast<unsigned long long>(report.dds_figures.state_samples_unread),
        static_cast<unsigned long long>(report.dds_figures.events_written),
        static_cast<unsigned long long>(report.dds_figures.write_failures));
  } else {
    std::printf("telemetry: DDS off (the telemetry thread drains the ring)\n");
  }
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
