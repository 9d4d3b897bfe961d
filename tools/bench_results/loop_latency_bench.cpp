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
#include <optional>
#include <string>

#include "config/ConfigLoader.hpp"
#include "tools/bench_results/BenchSupport.hpp"
#include "tools/bench_results/BuildPaths.hpp"
#include "tools/bench_results/LoopBench.hpp"
#include "tools/bench_results/ResultsFile.hpp"
#include "tools/cli/CommandLine.hpp"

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

const char* const kUsage =
    "usage: qrecover-loop-bench [--duration S] [--cpu N] [--priority P] [--telemetry-cpu N]\n"
    "                           [--config FILE] [--phase NAME] [--file F] [--no-record]\n"
    "                           [--allow-non-realtime] [--dds] [--dds-domain N]\n";

// What the command line says over the configuration's [loop] and [dds] (unset: the config's).
struct LoopOverrides {
  std::string config_path;
  std::optional<int> dds_domain;
  std::optional<int> cpu;
  std::optional<int> telemetry_cpu;
  std::optional<int> priority;
};

// The configuration first: the other options override what it says. False if it cannot load.
bool applyConfig(const LoopOverrides& overrides, LoopBenchOptions& bench) {
  if (!overrides.config_path.empty()) {
    const auto loaded = qrecover::config::loadFile(overrides.config_path);
    if (!loaded.ok()) {
      return false;
    }
    bench.config = *loaded.config;
  }
  bench.priority = overrides.priority.value_or(bench.config.loop.priority);
  bench.cpu = overrides.cpu.value_or(bench.config.loop.cpu);
  bench.telemetry_cpu = overrides.telemetry_cpu.value_or(bench.config.loop.telemetry_cpu);
  if (overrides.dds_domain) {
    bench.config.dds.domain_id = *overrides.dds_domain;
  }
  return true;
}

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, Options& options) {
  using qrecover::cli::within;
  LoopOverrides overrides;
  CLI::App app{"qrecover-loop-bench"};
  app.add_flag("!--no-record", options.record);
  app.add_flag("--allow-non-realtime", options.bench.allow_non_realtime);
  app.add_flag("--dds", options.bench.dds);
  app.add_option("--dds-domain", overrides.dds_domain)->check(within(0, 232));
  app.add_option("--config", overrides.config_path);
  app.add_option("--duration", options.bench.duration_s)->check(within(0.1, 3600.0));
  app.add_option("--cpu", overrides.cpu)->check(within(-1, 4095));
  app.add_option("--telemetry-cpu", overrides.telemetry_cpu)->check(within(-1, 4095));
  app.add_option("--priority", overrides.priority)->check(within(1, 99));
  app.add_option("--phase", options.phase);
  app.add_option("--file", options.file);
  qrecover::cli::Parsed parsed = qrecover::cli::parse(app, argc, argv);
  if (parsed.outcome == qrecover::cli::Outcome::kRun && !applyConfig(overrides, options.bench)) {
    parsed = {qrecover::cli::Outcome::kBad,
              "cannot load the configuration " + overrides.config_path};
  }
  return qrecover::cli::stopStatus(parsed, "qrecover-loop-bench", kUsage);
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

int run(Options& options) {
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

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  return qrecover::cli::parseThenRun(argc, argv, parseCommandLine, run);
}
