// qrecover-sim: one collision experiment in process, on qrecoverd's own loop core flying the plant
// (tools/sim/Experiment.hpp): the vehicle held while the daemon comes up and arms, then released
// toward the wall of a scenario, or free at altitude when the scenario has no wall (a free
// release: attitude and rate as given). Prints the mode timeline and the recovery figures.
//
//   qrecover-sim [--config FILE] [--baseline] [--after S] [--record CSV] [--truth CSV]
//                SCENARIO.toml
#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "config/Config.hpp"
#include "config/ConfigReport.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "records/CycleCsvRecorder.hpp"
#include "tools/cli/CommandLine.hpp"
#include "tools/plant/GroundTruthCsv.hpp"
#include "tools/sim/Experiment.hpp"

namespace {

const char* const kUsage =
    "usage: qrecover-sim [--config FILE] [--baseline] [--after S] [--record CSV] [--truth CSV]\n"
    "                    SCENARIO.toml\n"
    "\n"
    "Flies one collision experiment in process on qrecoverd's loop core and the plant:\n"
    "held still while the IMU comes up and the loop arms and streams a level setpoint at\n"
    "hover thrust, then released with the scenario's velocity (and attitude and rates).\n"
    "Prints the recovery automaton's transitions and the figures (time to the target set,\n"
    "peak tilt and rate, altitude lost), from the wall hit, or from the release when the\n"
    "scenario has no wall (a free release).\n"
    "\n"
    "  --config FILE  qrecoverd.toml (default: the embedded defaults)\n"
    "  --baseline     recovery off: the normal controller alone, PX4-like limits\n"
    "  --after S      seconds flown after the release (default 3)\n"
    "  --record CSV   every cycle record, as qrecoverd --record writes it\n"
    "  --truth CSV    the plant's ground truth every period, as qrecover-emu --truth writes it\n"
    "                 (same clock as the record)\n";

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

struct SimOptions {
  std::string config_path;  // empty: the embedded defaults
  bool baseline = false;
  double after_s = qrecover::sim::ExperimentSpec{}.after_s;
  std::string record_path;
  std::string truth_path;
  std::string scenario_path;
};

// The command line into `options`; the exit status when the program is not to go on.
std::optional<int> parseCommandLine(int argc, char** argv, SimOptions& options) {
  CLI::App app{"qrecover-sim"};
  app.add_option("--config", options.config_path);
  app.add_flag("--baseline", options.baseline);
  app.add_option("--after", options.after_s)->check(qrecover::cli::aboveUpTo(0.0, 60.0));
  app.add_option("--record", options.record_path);
  app.add_option("--truth", options.truth_path);
  app.add_option("SCENARIO.toml", options.scenario_path)->required();
  return qrecover::cli::stopStatus(qrecover::cli::parse(app, argc, argv), "qrecover-sim", kUsage);
}

File openForWriting(const std::string& path) {
  File file(std::fopen(path.c_str(), "w"));
  if (!file) {
    std::fprintf(stderr, "qrecover-sim: cannot write %s\n", path.c_str());
  }
  return file;
}

int run(SimOptions& options) {
  qrecover::sim::ExperimentSpec spec;
  spec.config = qrecover::config::defaults();
  spec.after_s = options.after_s;
  if (!options.config_path.empty()) {
    const auto loaded =
        qrecover::config::loadFileOrReport(options.config_path, stderr, "qrecover-sim");
    if (!loaded) {
      return 1;
    }
    spec.config = *loaded;
    spec.config_file = options.config_path;
  }
  const std::string& scenario_path = options.scenario_path;
  const bool baseline = options.baseline;
  const std::string& record_path = options.record_path;
  const std::string& truth_path = options.truth_path;
  try {
    spec.scenario = qrecover::plant::loadScenario(scenario_path);
  } catch (const qrecover::plant::ScenarioError& e) {
    for (const std::string& message : e.messages()) {
      std::fprintf(stderr, "qrecover-sim: %s\n", message.c_str());
    }
    return 1;
  }
  spec.config.recovery.enabled = !baseline;
  // The guard table as qrecoverd would load it for this config: a mismatch is an error here too.
  if (const auto guard = qrecover::daemon::loadStartGuard(spec.config, spec.config_file);
      !guard.error.empty()) {
    std::fprintf(stderr, "qrecover-sim: %s\n", guard.error.c_str());
    return 1;
  }
  File record_file;
  std::unique_ptr<qrecover::daemon::CycleCsvRecorder> recorder;
  if (!record_path.empty()) {
    if (record_file = openForWriting(record_path); !record_file) {
      return 1;
    }
    recorder = std::make_unique<qrecover::daemon::CycleCsvRecorder>(record_file.get());
    spec.on_record = [&](const qrecover::daemon::Record& r) { recorder->consume(r); };
  }
  File truth_file;
  std::unique_ptr<qrecover::plant::GroundTruthCsv> truth;
  if (!truth_path.empty()) {
    if (truth_file = openForWriting(truth_path); !truth_file) {
      return 1;
    }
    truth = std::make_unique<qrecover::plant::GroundTruthCsv>(truth_file.get());
    truth->writeHeader();
    spec.on_step = [&](std::int64_t time_ns, const qrecover::plant::Quadrotor& plant) {
      truth->writeRow(time_ns, plant);
    };
  }
  const qrecover::sim::ExperimentResult r = qrecover::sim::runExperiment(spec);
  std::printf("qrecover-sim: %s, %s: armed %s, ", scenario_path.c_str(),
              baseline ? "baseline" : "recovery strategy", r.armed ? "yes" : "no");
  if (r.free_release) {
    std::printf("free release (no wall): times count from the release\n");
  } else if (!r.impact) {
    std::printf("the wall was never touched in the %.1f s flown after the release\n", spec.after_s);
    return 1;
  } else {
    std::printf("wall hit %.3f s after the release\n", r.impact_s);
    std::printf("  detected %.1f ms after the first contact\n", r.detection_delay_s * 1e3);
  }
  for (const qrecover::sim::ModeStep& m : r.modes) {
    std::printf("  %+7.3f s  -> %-9s (%s)\n", m.time_s, qrecover::control::toString(m.to),
                qrecover::control::toString(m.cause));
  }
  const char* origin = r.free_release ? "release" : "impact";
  if (r.time_to_target_s >= 0.0) {
    std::printf("  in the target set %.3f s after the %s%s\n", r.time_to_target_s, origin,
                r.crashed ? ", but the ground was touched" : "");
  } else {
    std::printf("  never in the target set\n");
  }
  std::printf(
      "  recovered %s; peak tilt %.1f deg, peak rate %.0f deg/s, altitude lost %.2f m, crashed "
      "%s, later wall contacts %d\n",
      r.recovered ? "yes" : "no", r.peak_tilt_deg, r.peak_rate_deg_s, r.altitude_lost_m,
      r.crashed ? "yes" : "no", r.wall_contacts);
  return r.recovered ? 0 : 3;
}

}  // namespace

int main(int argc, char** argv) {
  return qrecover::cli::parseThenRun(argc, argv, parseCommandLine, run);
}
