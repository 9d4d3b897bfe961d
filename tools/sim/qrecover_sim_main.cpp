// qrecover-sim: one collision experiment in process, on qrecoverd's own loop core flying the plant
// (tools/sim/Experiment.hpp): the vehicle held while the daemon comes up and arms, then released
// toward the wall of a scenario, or free at altitude when the scenario has no wall (a free
// release: attitude and rate as given). Prints the mode timeline and the recovery figures.
//
//   qrecover-sim [--config FILE] [--baseline] [--after S] [--record CSV] [--truth CSV]
//                SCENARIO.toml
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "config/Config.hpp"
#include "config/ConfigReport.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "records/CycleCsvRecorder.hpp"
#include "tools/plant/GroundTruthCsv.hpp"
#include "tools/sim/Experiment.hpp"

namespace {

int usage() {
  std::fputs(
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
      "                 (same clock as the record)\n",
      stderr);
  return 2;
}

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

File openForWriting(const std::string& path) {
  File file(std::fopen(path.c_str(), "w"));
  if (!file) {
    std::fprintf(stderr, "qrecover-sim: cannot write %s\n", path.c_str());
  }
  return file;
}

}  // namespace

int main(int argc, char** argv) {
  qrecover::sim::ExperimentSpec spec;
  spec.config = qrecover::config::defaults();
  std::string scenario_path;
  bool baseline = false;
  std::string record_path;
  std::string truth_path;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--baseline") {
      baseline = true;
    } else if (arg == "--config" && i + 1 < argc) {
      const auto loaded = qrecover::config::loadFileOrReport(argv[++i], stderr, "qrecover-sim");
      if (!loaded) {
        return 1;
      }
      spec.config = *loaded;
      spec.config_file = argv[i];
    } else if (arg == "--after" && i + 1 < argc) {
      spec.after_s = std::strtod(argv[++i], nullptr);
      if (!(spec.after_s > 0.0 && spec.after_s <= 60.0)) {
        std::fprintf(stderr, "qrecover-sim: --after must be in (0, 60] s\n");
        return 2;
      }
    } else if (arg == "--record" && i + 1 < argc) {
      record_path = argv[++i];
    } else if (arg == "--truth" && i + 1 < argc) {
      truth_path = argv[++i];
    } else if (!arg.empty() && arg[0] != '-' && scenario_path.empty()) {
      scenario_path = arg;
    } else {
      return usage();
    }
  }
  if (scenario_path.empty()) {
    return usage();
  }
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
