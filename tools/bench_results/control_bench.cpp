// qrecover-control-bench: the cost of one control step of the real-time loop, recorded in
// bench/results.json (benchmark "recovery_control_step"):
//
//   detector_ns_per_sample   CollisionDetector::update for one IMU sample
//   modes_ns_per_step        FlightModes::step with the tilt coordinates of the attitude, the
//                            shipped guard table as its IDLING -> RECOVERY guard
//   guard_lookup_ns          GuardTable::value alone (both axes, bilinear): benchmark
//                            "recovery_guard_lookup"
//   controller_ns_per_step   AttitudeThrustController::step in RECOVERY: attitude (eq. 13-16),
//                            rate (eq. 17), collective cut, allocation, motor model
//   control_step_ns          the three together: what one 1 kHz cycle spends deciding the motors
//
// The inputs (a tumbling attitude, noisy samples, 4096 of them) are made before the clock starts.
// Each figure is the median of several timed runs after an untimed warm-up.
//
//   qrecover-control-bench [--file F] [--no-record] [--runs N] [--steps N]
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>
#include <string>
#include <vector>

#include "config/ShippedConfigFile.hpp"
#include "control/AttitudeThrustController.hpp"
#include "control/FlightModes.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "estimation/CollisionDetector.hpp"
#include "tools/bench_results/BenchSupport.hpp"
#include "tools/bench_results/BuildPaths.hpp"
#include "tools/bench_results/MotionInputs.hpp"
#include "tools/bench_results/ResultsFile.hpp"
#include "tools/cli/CommandLine.hpp"

namespace {

using qrecover::bench::BenchClock;
using qrecover::bench::keep;
using qrecover::bench::medianOfRuns;
using qrecover::bench::secondsOf;

constexpr const char* kBenchmark = "recovery_control_step";
constexpr std::size_t kTableSize = 4096;
constexpr std::int64_t kPeriodNs = 1'000'000;

using Input = qrecover::bench::MotionInput;

std::vector<Input> makeTable() {
  return qrecover::bench::makeMotionInputs(kTableSize, 2, qrecover::bench::kTumbleRates);
}

double detectorNs(const std::vector<Input>& table, std::uint64_t steps) {
  qrecover::estimation::CollisionDetector detector;
  const auto start = BenchClock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    Input in = table[k % kTableSize];
    in.sample.time_ns = static_cast<std::int64_t>(k + 1) * kPeriodNs;
    keep(detector.update(in.sample, in.q, in.rate, 5.26));
  }
  return secondsOf(BenchClock::now() - start) * 1e9 / static_cast<double>(steps);
}

double modesNs(const std::vector<Input>& table, const qrecover::control::ReachabilityGuard& guard,
               std::uint64_t steps) {
  qrecover::control::FlightModes modes({}, guard);
  const auto start = BenchClock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    const Input& in = table[k % kTableSize];
    // A collision every 4096 cycles, so every mode's row runs.
    const bool hit = k % kTableSize == 0;
    keep(modes.step({.now_ns = static_cast<std::int64_t>(k + 1) * kPeriodNs,
                     .collision_detected = hit,
                     .contact_active = hit,
                     .strong_collision = true,
                     .state = qrecover::control::tiltCoordinates(in.q, in.rate)}));
  }
  return secondsOf(BenchClock::now() - start) * 1e9 / static_cast<double>(steps);
}

double guardNs(const std::vector<qrecover::control::GuardState>& states,
               const qrecover::control::ReachabilityGuard& guard, std::uint64_t steps) {
  const auto start = BenchClock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    keep(guard.value(states[k % kTableSize]));
  }
  return secondsOf(BenchClock::now() - start) * 1e9 / static_cast<double>(steps);
}

double controllerNs(const std::vector<Input>& table, std::uint64_t steps) {
  qrecover::control::AttitudeThrustController controller;
  const auto start = BenchClock::now();
  for (std::uint64_t k = 0; k < steps; ++k) {
    const Input& in = table[k % kTableSize];
    keep(controller.step({.q_world_from_body = in.q,
                          .rate_rad_s = in.rate,
                          .q_setpoint = Eigen::Quaterniond::Identity(),
                          .collective_thrust_n = 5.26,
                          .battery_voltage_v = 15.8,
                          .dt_s = 1e-3,
                          .profile = qrecover::control::ControlProfile::kRecovery}));
  }
  return secondsOf(BenchClock::now() - start) * 1e9 / static_cast<double>(steps);
}

const char* const kUsage =
    "usage: qrecover-control-bench [--file F] [--no-record] [--runs N] [--steps N]\n";

struct Options {
  std::string file = qrecover::bench::defaultResultsPath().string();
  bool record = true;
  int runs = 7;
  std::uint64_t steps = 2'000'000;
};

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, Options& options) {
  using qrecover::cli::atLeast;
  CLI::App app{"qrecover-control-bench"};
  app.add_option("--file", options.file);
  app.add_flag("!--no-record", options.record);
  app.add_option("--runs", options.runs)->check(atLeast(1));
  app.add_option("--steps", options.steps)->check(atLeast(1));
  return qrecover::cli::stopStatus(qrecover::cli::parse(app, argc, argv), "qrecover-control-bench",
                                   kUsage);
}

int run(Options& options) {
  const std::string& file = options.file;
  const bool record = options.record;
  const int runs = options.runs;
  const std::uint64_t steps = options.steps;
  const std::vector<Input> table = makeTable();
  const qrecover::daemon::RecoveryGuardLoad guard = qrecover::daemon::loadRecoveryGuard(
      qrecover::config::defaults(), qrecover::config::shippedConfigFile());
  if (!guard.table) {
    std::fprintf(stderr, "qrecover-control-bench: %s\n", guard.error.c_str());
    return EXIT_FAILURE;
  }
  // Tumbling states: rates up to 8 rad/s and every tilt, inside and outside the set.
  std::vector<qrecover::control::GuardState> states;
  for (const Input& in : table) {
    states.push_back(qrecover::control::tiltCoordinates(in.q, in.rate));
  }
  const double lookup = medianOfRuns(runs, [&] { return guardNs(states, *guard.table, steps); });
  std::printf("guard table lookup:   %8.1f ns/evaluation\n", lookup);
  const double detector = medianOfRuns(runs, [&] { return detectorNs(table, steps); });
  std::printf("collision detector:   %8.1f ns/sample\n", detector);
  const double modes = medianOfRuns(runs, [&] { return modesNs(table, *guard.table, steps); });
  std::printf("flight modes:         %8.1f ns/step\n", modes);
  const double controller = medianOfRuns(runs, [&] { return controllerNs(table, steps); });
  std::printf("controller (RECOVERY):%8.1f ns/step\n", controller);
  const double total = detector + modes + controller;
  std::printf("one control step:     %8.1f ns\n", total);
  if (!record) {
    return EXIT_SUCCESS;
  }
  if (const char* why = qrecover::bench::unrepresentativeBuild()) {
    std::fprintf(stderr, "not recorded: this is %s\n", why);
    return EXIT_SUCCESS;
  }
  try {
    auto results = qrecover::bench::ResultsFile::open(file);
    auto rounded = [](double ns) { return std::round(ns * 10.0) / 10.0; };
    results.record(kBenchmark, "detector_ns_per_sample", "ns", rounded(detector));
    results.record(kBenchmark, "modes_ns_per_step", "ns", rounded(modes));
    results.record(kBenchmark, "controller_ns_per_step", "ns", rounded(controller));
    results.record(kBenchmark, "control_step_ns", "ns", rounded(total));
    results.record("recovery_guard_lookup", "guard_lookup_ns", "ns", rounded(lookup));
    results.save();
    std::printf("recorded in %s\n", results.path().c_str());
  } catch (const std::exception& error) {
    std::fprintf(stderr, "qrecover-control-bench: %s\n", error.what());
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}

}  // namespace

int main(int argc, char** argv) {
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  return qrecover::cli::parseThenRun(argc, argv, parseCommandLine, run);
}
