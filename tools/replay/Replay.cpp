#include "tools/replay/Replay.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>

#include "can/esc/EscLinkFromConfig.hpp"
#include "daemon/core/ImuPipeline.hpp"
#include "daemon/core/LoopCore.hpp"
#include "daemon/rt/SpscRing.hpp"
#include "records/CycleFields.hpp"
#include "tools/replay/ReplayPorts.hpp"

namespace qrecover::replay {
namespace {

using daemon::CycleRecord;

// One compared output: how to read it, and its tolerance |a - b| <= abs + rel max(|a|, |b|)
// (zero for integers, flags and modes; the table's Compare column says why these values).
struct ComparedField {
  std::string name;
  std::function<double(const CycleRecord&)> value;
  double abs_tolerance = 0.0;
  double rel_tolerance = 0.0;
};

// The compared fields of the field table (records/CycleFields.hpp), in its order; an array
// compared element by element under its CSV column names.
struct ComparedFieldCollector {
  std::vector<ComparedField>& f;

  template <class T>
  void field(T CycleRecord::*member, const daemon::fields::FieldSpec& spec) {
    if (!spec.compare.compared) {
      return;
    }
    const auto add = [&](std::string name, std::function<double(const CycleRecord&)> value) {
      f.push_back({std::move(name), std::move(value), spec.compare.abs, spec.compare.rel});
    };
    if constexpr (requires(T t) { t.size(); }) {
      for (std::size_t i = 0; i < T{}.size(); ++i) {
        add(spec.csv_prefix + daemon::fields::elementLabel(spec.labels, i) + spec.csv_suffix,
            [member, i](const CycleRecord& r) { return static_cast<double>((r.*member)[i]); });
      }
    } else {
      add(std::string(spec.csv_prefix) + spec.csv_suffix,
          [member](const CycleRecord& r) { return static_cast<double>(r.*member); });
    }
  }

  // The arrays of structs are the cycle's inputs: fed to the core, never compared.
  template <class A, class Sub>
  void nested(A CycleRecord::* /*member*/, const daemon::fields::NestedSpec& /*spec*/,
              Sub /*sub*/) {}
};

std::vector<ComparedField> comparedFields() {
  std::vector<ComparedField> f;
  daemon::fields::forEachCycleField(ComparedFieldCollector{f});
  return f;
}

// The loop core's cycle records, as they come out of each step.
class LastCycleSink final : public daemon::OutputSink {
 public:
  void publish(const daemon::Record& record) noexcept override {
    if (record.kind == daemon::Record::Kind::kCycle) {
      last_ = record.cycle;
    }
  }
  [[nodiscard]] const std::optional<CycleRecord>& last() const noexcept { return last_; }
  void clear() noexcept { last_.reset(); }

 private:
  std::optional<CycleRecord> last_;
};

std::string notReplayable(const CycleRecord& r) {
  if (r.imu_samples > daemon::kRecordedImuSamples) {
    return "cycle " + std::to_string(r.cycle) + " read " + std::to_string(r.imu_samples) +
           " IMU samples; a record keeps " + std::to_string(daemon::kRecordedImuSamples);
  }
  if (r.commands_taken > daemon::kRecordedCommands) {
    return "cycle " + std::to_string(r.cycle) + " took " + std::to_string(r.commands_taken) +
           " commands; a record keeps " + std::to_string(daemon::kRecordedCommands);
  }
  return {};
}

}  // namespace

ReplayResult replay(const config::Config& config, const control::ReachabilityGuard* guard,
                    const std::vector<CycleRecord>& cycles) {
  ReplayResult result;
  if (cycles.empty()) {
    result.stopped = "the recording has no cycles";
    return result;
  }
  daemon::ManualClock clock(cycles.front().time_ns);
  const daemon::ImuStageConfig stage = daemon::imuPipelineConfigFrom(config);  // no driver
  ReplayImu imu(stage);
  const can::EscLinkConfig link_config = can::escLinkConfigFrom(config);
  ReplayEscBus bus(link_config);
  can::EscLink link(bus, link_config);
  rt::SpscRing<daemon::Command> commands(2 * daemon::kRecordedCommands);
  LastCycleSink sink;
  daemon::LoopCoreConfig core_config = daemon::loopCoreConfigFrom(config);
  core_config.guard = guard;
  daemon::LoopCore core(core_config, clock, imu, link, commands, sink);

  const CycleRecord& first = cycles.front();
  if (first.cycle != 0 && first.imu_status == daemon::ImuStatus::kReady) {
    // Not from the daemon's start: the estimator starts from the recorded estimate, so the replay
    // is close but not exact (the recorded state is rounded to float32, the first sample's
    // accelerometer unused).
    result.started_at_daemon_start = false;
    imu.seed(Eigen::Quaterniond(first.attitude_wxyz[0], first.attitude_wxyz[1],
                                first.attitude_wxyz[2], first.attitude_wxyz[3]),
             Eigen::Vector3d(first.gyro_bias_rad_s[0], first.gyro_bias_rad_s[1],
                             first.gyro_bias_rad_s[2]));
  } else if (first.cycle != 0) {
    result.started_at_daemon_start = false;
  }

  const std::vector<ComparedField> fields = comparedFields();
  for (std::size_t i = 0; i < cycles.size(); ++i) {
    const CycleRecord& recorded = cycles[i];
    if (i > 0 && recorded.cycle != cycles[i - 1].cycle + 1) {
      result.stopped = "gap after cycle " + std::to_string(cycles[i - 1].cycle) + ": " +
                       std::to_string(recorded.cycle - cycles[i - 1].cycle - 1) +
                       " cycles missing (ring drops or lost samples)";
      break;
    }
    if (const std::string why = notReplayable(recorded); !why.empty()) {
      result.stopped = why;
      break;
    }
    clock.set(recorded.time_ns);
    core.setShellCounters(recorded.late_wakeups, recorded.missed_periods);
    imu.load(recorded);
    bus.load(recorded);
    for (std::size_t c = 0; c < recorded.commands_taken; ++c) {
      (void)commands.tryPush(recorded.commands[c]);
    }
    sink.clear();
    core.step();
    ++result.cycles_replayed;
    if (!sink.last()) {
      result.stopped = "the core published no cycle record";  // never: step() always does
      break;
    }
    const CycleRecord& replayed = *sink.last();
    bool differs = false;
    for (const ComparedField& field : fields) {
      const double a = field.value(recorded);
      const double b = field.value(replayed);
      const double tolerance =
          field.abs_tolerance + field.rel_tolerance * std::max(std::abs(a), std::abs(b));
      if (!(std::abs(a - b) <= tolerance)) {
        differs = true;
        auto it = std::find_if(result.differences.begin(), result.differences.end(),
                               [&](const FieldDifferences& d) { return d.field == field.name; });
        if (it == result.differences.end()) {
          result.differences.push_back({.field = field.name,
                                        .cycles = 0,
                                        .first_cycle = recorded.cycle,
                                        .recorded = a,
                                        .replayed = b});
          it = std::prev(result.differences.end());
        }
        ++it->cycles;
      }
    }
    result.cycles_different += differs ? 1 : 0;
  }
  return result;
}

std::string describe(const ReplayResult& result) {
  std::string text;
  char line[256];
  std::snprintf(line, sizeof line, "replayed %llu cycles%s: %llu differ\n",
                static_cast<unsigned long long>(result.cycles_replayed),
                result.started_at_daemon_start ? ""
                                               : " (from a record after the daemon's start: "
                                                 "seeded from its estimate, approximate)",
                static_cast<unsigned long long>(result.cycles_different));
  text += line;
  if (!result.differences.empty()) {
    const FieldDifferences& first = result.differences.front();
    std::snprintf(line, sizeof line,
                  "first difference: cycle %llu, %s recorded %.9g, replayed %.9g\n",
                  static_cast<unsigned long long>(first.first_cycle), first.field.c_str(),
                  first.recorded, first.replayed);
    text += line;
    for (const FieldDifferences& d : result.differences) {
      std::snprintf(line, sizeof line, "  %-26s %llu cycles, first at cycle %llu\n",
                    d.field.c_str(), static_cast<unsigned long long>(d.cycles),
                    static_cast<unsigned long long>(d.first_cycle));
      text += line;
    }
  }
  if (!result.stopped.empty()) {
    text += "stopped: " + result.stopped + "\n";
  }
  if (result.identical()) {
    text += "no difference\n";
  }
  return text;
}

}  // namespace qrecover::replay
