#include "tools/bench_results/LoopBench.hpp"

#include <pthread.h>
#include <sched.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <memory>
#include <span>
#include <string>

#include "can/esc/EscLink.hpp"
#include "can/esc/EscLinkFromConfig.hpp"
#include "can/memory/MemoryCanBus.hpp"
#include "config/ShippedConfigFile.hpp"
#include "daemon/core/ImuPipeline.hpp"
#include "daemon/core/LoopCore.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "daemon/rt/SpscRing.hpp"
#include "realtime/MonotonicClock.hpp"
#include "realtime/RealtimeLoop.hpp"
#include "realtime/RealtimeSetup.hpp"
#include "realtime/RingSink.hpp"
#include "realtime/TelemetryThread.hpp"
#include "telemetry/DdsPublisher.hpp"
#include "tools/emulator/EscBank.hpp"
#include "tools/emulator/VehicleEmulator.hpp"
#include "tools/plant/ScenarioPlant.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::bench {
namespace {

using daemon::monotonicNowNs;

/// The stages as reported: the core's compute stages (daemon::LoopStage order), then its I/O.
constexpr std::size_t kComputeStages = daemon::kLoopStageCount;
enum IoSlot : std::size_t { kSpiIo = kComputeStages, kCanReceiveIo, kCanSendIo, kSlots };
constexpr std::array<const char*, kSlots> kSlotNames = {
    "shell_report", "driver",  "estimator",      "detector",   "commands",
    "esc_receive",  "vehicle", "modes",          "controller", "can_send",
    "ring_push",    "spi_io",  "can_receive_io", "can_send_io"};

/// The core's stage observer: the time from one stage's end to the next belongs to the next,
/// less what the I/O decorators measured inside it (reported on its own).
class StageTimer final : public daemon::StageObserver {
 public:
  void begin(std::int64_t now_ns) noexcept {
    slots_.fill(0);
    last_ns_ = now_ns;
    io_at_last_ns_ = 0;
  }
  void stageEnded(daemon::LoopStage stage) noexcept override {
    const std::int64_t now = monotonicNowNs();
    const std::int64_t io = slots_[kSpiIo] + slots_[kCanReceiveIo] + slots_[kCanSendIo];
    slots_[static_cast<std::size_t>(stage)] += (now - last_ns_) - (io - io_at_last_ns_);
    last_ns_ = now;
    io_at_last_ns_ = io;
  }
  void addIo(IoSlot slot, std::int64_t ns) noexcept { slots_[slot] += ns; }
  [[nodiscard]] const std::array<std::int64_t, kSlots>& slots() const noexcept { return slots_; }

 private:
  std::array<std::int64_t, kSlots> slots_{};
  std::int64_t last_ns_ = 0;
  std::int64_t io_at_last_ns_ = 0;
};

/// The IMU's SPI bus: every transfer of the driver (here the register model, on the vehicle
/// spidev's ioctl).
class TimedSpiBus final : public spi::SpiBus {
 public:
  TimedSpiBus(spi::SpiBus& inner, StageTimer& timer) noexcept : inner_(inner), timer_(timer) {}
  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override {
    const std::int64_t start = monotonicNowNs();
    const bool ok = inner_.transfer(tx, rx);
    timer_.addIo(kSpiIo, monotonicNowNs() - start);
    return ok;
  }

 private:
  spi::SpiBus& inner_;
  StageTimer& timer_;
};

/// The EscLink's transport: every CAN send and receive of the core.
class TimedTransport final : public can::CanTransport {
 public:
  TimedTransport(can::CanTransport& inner, StageTimer& timer) noexcept
      : inner_(inner), timer_(timer) {}
  can::SendResult send(const can::CanFrame& frame) noexcept override {
    const std::int64_t start = monotonicNowNs();
    const can::SendResult result = inner_.send(frame);
    timer_.addIo(kCanSendIo, monotonicNowNs() - start);
    return result;
  }
  bool receive(can::CanFrame& frame) noexcept override {
    const std::int64_t start = monotonicNowNs();
    const bool got = inner_.receive(frame);
    timer_.addIo(kCanReceiveIo, monotonicNowNs() - start);
    return got;
  }
  [[nodiscard]] const can::TransportCounters& counters() const noexcept override {
    return inner_.counters();
  }

 private:
  can::CanTransport& inner_;
  StageTimer& timer_;
};

std::array<emu::EmulatedEscConfig, emu::EscBank::kEscCount> escBankOf(const config::Config& cfg) {
  std::array<emu::EmulatedEscConfig, emu::EscBank::kEscCount> bank{};
  for (std::size_t i = 0; i < bank.size(); ++i) {
    bank[i].node_id = static_cast<std::uint8_t>(cfg.esc.node_ids[i]);
    bank[i].esc_index = static_cast<std::uint8_t>(cfg.esc.esc_index[i]);
  }
  return bank;
}

/// Free flight far above the ground, the IMU at the rate the daemon reads it.
plant::Scenario heldScenario(const config::Config& config) {
  plant::Scenario scenario;
  scenario.source = "qrecover-loop-bench";
  scenario.imu.odr_hz = config.imu.odr_hz;
  return scenario;
}

std::unique_ptr<control::GuardTable> guardFor(const config::Config& config) {
  if (!config.recovery.enabled) {
    return nullptr;
  }
  daemon::RecoveryGuardLoad load =
      daemon::loadRecoveryGuard(config, qrecover::config::shippedConfigFile());
  return std::move(load.table);  // null on failure: IDLING ends on its timeout
}

daemon::LoopCoreConfig coreConfigOf(const config::Config& config,
                                    const control::ReachabilityGuard* guard) {
  daemon::LoopCoreConfig core = daemon::loopCoreConfigFrom(config);
  core.guard = guard;
  return core;
}

/// One measured cycle [ns].
struct Sample {
  std::int64_t lateness_ns, cycle_ns, emulator_ns;
  std::array<std::int64_t, kSlots> stages;
};

/// The vehicle and the daemon's loop core over it; the Core RealtimeLoop runs. Its step() brings
/// the emulated world up to now (untimed), gives the operator's commands (arm once the IMU is
/// ready, then a level setpoint every 20 ms, as qrecoverctl streams at 50 Hz), times the core's
/// step and keeps the sample. It sets `stop` when the measurement is complete or warm-up failed.
class BenchCore {
 public:
  BenchCore(const config::Config& config, std::int64_t start_ns, std::size_t cycles,
            std::uint64_t warmup_limit, std::atomic<bool>& stop)
      : config_(config),
        esc_port_(bus_.addPort()),
        loop_port_(bus_.addPort()),
        escs_(esc_port_, escBankOf(config)),
        plant_(heldScenario(config), start_ns),
        vehicle_(plant_, {.hold_until_ns = std::numeric_limits<std::int64_t>::max()}, start_ns),
        timed_port_(loop_port_, timer_),
        link_(timed_port_, can::escLinkConfigFrom(config)),
        timed_spi_(vehicle_.imuRegisters(), timer_),
        pipeline_(timed_spi_, daemon::imuPipelineConfigFrom(config)),
        ring_sink_(records_),
        guard_(guardFor(config)),
        core_(coreConfigOf(config, guard_.get()), clock_, pipeline_, link_, commands_, ring_sink_),
        setpoint_(sim::levelHoverSetpoint(config, 0.0)),
        warmup_limit_(warmup_limit),
        stop_(stop) {
    samples_.resize(cycles);  // touched here: no page fault in the loop
    bus_.setTime(start_ns);
    pipeline_.setStageObserver(&timer_);
    core_.setStageObserver(&timer_);
  }

  void attach(const daemon::RealtimeLoop<BenchCore>& loop) noexcept { loop_ = &loop; }

  void setShellCounters(std::uint64_t late_wakeups, std::uint64_t missed_periods) noexcept {
    core_.setShellCounters(late_wakeups, missed_periods);
  }
  void shutdown() noexcept { core_.shutdown(); }

  void step() noexcept {
    const std::int64_t world_start = monotonicNowNs();
    advanceWorld(world_start);
    operate();
    const std::int64_t start = monotonicNowNs();
    timer_.begin(start);
    core_.step();
    const std::int64_t end = monotonicNowNs();
    vehicle_.takeEscOutputs(escs_);
    const std::int64_t world_end = monotonicNowNs();
    ++cycle_;
    if (measured_ < samples_.size() && measuring()) {
      samples_[measured_++] = Sample{loop_->counters().last_lateness_ns, end - start,
                                     (start - world_start) + (world_end - end), timer_.slots()};
      if (core_.state() != daemon::VehicleState::kArmed) {
        ++unarmed_cycles_;
      }
      if (measured_ == samples_.size()) {
        stop_.store(true, std::memory_order_relaxed);
      }
    } else if (measured_ == 0 && cycle_ > warmup_limit_) {
      stop_.store(true, std::memory_order_relaxed);
    }
  }

  [[nodiscard]] const std::vector<Sample>& samples() const noexcept { return samples_; }
  [[nodiscard]] std::size_t measured() const noexcept { return measured_; }
  [[nodiscard]] std::uint64_t warmupCycles() const noexcept { return measure_from_; }
  [[nodiscard]] bool armedThroughout() const noexcept {
    return measured_ > 0 && unarmed_cycles_ == 0;
  }
  [[nodiscard]] rt::SpscRing<daemon::Record>& records() noexcept { return records_; }
  /// The emulated ESCs' command timeouts since the start.
  [[nodiscard]] std::uint64_t escTimeouts() const noexcept {
    std::uint64_t sum = 0;
    for (std::size_t i = 0; i < emu::EscBank::kEscCount; ++i) {
      sum += escs_.esc(i).counters().timeouts;
    }
    return sum;
  }
  [[nodiscard]] std::uint64_t escTimeoutsAtStart() const noexcept { return timeouts_at_start_; }
  /// The shell's late wake-ups and missed periods when the measurement began.
  [[nodiscard]] std::uint64_t lateAtStart() const noexcept { return late_at_start_; }
  [[nodiscard]] std::uint64_t missedAtStart() const noexcept { return missed_at_start_; }

 private:
  void advanceWorld(std::int64_t now_ns) noexcept {
    bus_.setTime(now_ns);
    vehicle_.advanceTo(now_ns);
    vehicle_.reportRotorsTo(escs_);
    escs_.step(now_ns);
  }

  void operate() noexcept {
    // Again every second while refused before the measurement (an ESC not yet heard from, say).
    const bool ask = !arm_sent_ || (measure_from_ == 0 && cycle_ % 1000 == 0 &&
                                    core_.state() != daemon::VehicleState::kArmed);
    if (ask && core_.imu().status == daemon::ImuStatus::kReady) {
      arm_sent_ =
          commands_.tryPush({.kind = daemon::CommandKind::kArm, .request_id = 1}) || arm_sent_;
    }
    if (arm_sent_ && cycle_ % 20 == 0) {
      (void)commands_.tryPush(setpoint_);
    }
  }

  /// From half a second after arming: the setpoint stream runs, the controller is on.
  bool measuring() noexcept {
    if (measure_from_ == 0) {
      if (core_.state() != daemon::VehicleState::kArmed) {
        return false;
      }
      if (armed_at_ == 0) {
        armed_at_ = cycle_;
      }
      if (cycle_ < armed_at_ + 500) {
        return false;
      }
      measure_from_ = cycle_;
      missed_at_start_ = loop_->counters().missed_periods;
      late_at_start_ = loop_->counters().late_wakeups;
      timeouts_at_start_ = escTimeouts();
    }
    return true;
  }

  config::Config config_;
  daemon::MonotonicClock clock_;
  can::MemoryCanBus bus_{4};
  can::MemoryCanBus::Port& esc_port_;
  can::MemoryCanBus::Port& loop_port_;
  emu::EscBank escs_;
  plant::ScenarioPlant plant_;
  emu::VehicleEmulator vehicle_;
  StageTimer timer_;
  TimedTransport timed_port_;
  can::EscLink link_;
  TimedSpiBus timed_spi_;
  daemon::ImuPipeline pipeline_;
  rt::SpscRing<daemon::Command> commands_{64};
  rt::SpscRing<daemon::Record> records_{1 << 14};
  daemon::RingSink ring_sink_;
  std::unique_ptr<control::GuardTable> guard_;
  daemon::LoopCore core_;
  daemon::Command setpoint_;
  std::uint64_t warmup_limit_;
  std::atomic<bool>& stop_;
  const daemon::RealtimeLoop<BenchCore>* loop_ = nullptr;

  std::vector<Sample> samples_;
  std::size_t measured_ = 0;
  std::uint64_t cycle_ = 0;
  std::uint64_t armed_at_ = 0;
  std::uint64_t measure_from_ = 0;
  std::uint64_t missed_at_start_ = 0;
  std::uint64_t late_at_start_ = 0;
  std::uint64_t timeouts_at_start_ = 0;
  bool arm_sent_ = false;
  std::uint64_t unarmed_cycles_ = 0;  // measured cycles that ended not ARMED
};

/// A consumer of the daemon's telemetry thread beside the journal's place: counts the events that
/// say the loop failed the vehicle. Read after the thread stopped.
class EventCounter final : public daemon::RecordConsumer {
 public:
  void consume(const daemon::Record& record) override {
    if (record.kind != daemon::Record::Kind::kEvent) {
      return;
    }
    if (record.event.kind == daemon::EventKind::kEscStale) {
      ++esc_stale;
    } else if (record.event.kind == daemon::EventKind::kOverrun) {
      ++overruns;
    }
  }
  std::uint64_t esc_stale = 0;
  std::uint64_t overruns = 0;
};

template <class Field>
Percentiles percentilesOfField(const std::vector<Sample>& samples, std::size_t count, Field field) {
  std::vector<std::int64_t> values(count);
  for (std::size_t i = 0; i < count; ++i) {
    values[i] = field(samples[i]);
  }
  return percentilesOf(std::move(values));
}

}  // namespace

Percentiles percentilesOf(std::vector<std::int64_t> values) {
  if (values.empty()) {
    return {};
  }
  std::sort(values.begin(), values.end());
  // Nearest rank: the smallest value with at least fraction p of the values at or below it.
  auto rank = [&](double p) {
    const auto index = static_cast<std::size_t>(std::ceil(p * static_cast<double>(values.size())));
    return static_cast<double>(values[std::clamp<std::size_t>(index, 1, values.size()) - 1]);
  };
  return {static_cast<double>(values.front()), rank(0.5), rank(0.99), rank(0.999),
          static_cast<double>(values.back())};
}

LoopBenchReport runLoopBench(const LoopBenchOptions& options) {
  LoopBenchReport report;
  const int rate_hz = std::max(options.config.loop.rate_hz, 1);
  const std::int64_t period_ns = 1'000'000'000 / rate_hz;
  const auto cycles = static_cast<std::size_t>(std::llround(options.duration_s * rate_hz));
  const auto warmup_limit =
      static_cast<std::uint64_t>(std::llround(options.warmup_limit_s * rate_hz));

  daemon::RealtimeOptions rt;
  rt.priority = options.priority;
  rt.cpu = options.cpu;
  rt.allow_non_realtime = options.allow_non_realtime;
  const daemon::RealtimeStatus memory = daemon::lockProcessMemory(rt);
  report.memory_locked = memory.memory_locked;
  if (!memory.ok) {
    report.error = memory.message;
    return report;
  }
  std::string notes = memory.warning;
  if (const std::string latency = daemon::holdCpuWakeupLatency(0); !latency.empty()) {
    notes += (notes.empty() ? "" : "; ") + latency;
  }

  // DDS before the loop's thread turns real-time: Cyclone's own threads stay SCHED_OTHER.
  std::unique_ptr<telemetry::DdsPublisher> dds;
  if (options.dds) {
    std::string error;
    dds =
        telemetry::DdsPublisher::create(telemetry::ddsPublisherOptionsFrom(options.config), error);
    if (!dds) {
      report.error = "DDS: " + error;
      return report;
    }
  }
  report.dds = options.dds;

  std::atomic<bool> stop{false};
  auto core = std::make_unique<BenchCore>(options.config, monotonicNowNs(),
                                          std::max<std::size_t>(cycles, 1), warmup_limit, stop);
  daemon::RealtimeLoop<BenchCore> loop(*core, period_ns);
  core->attach(loop);

  EventCounter events;
  std::vector<daemon::RecordConsumer*> consumers{&events};
  if (dds) {
    consumers.push_back(dds.get());
  }
  auto telemetry = std::make_unique<daemon::TelemetryThread>(core->records(), std::move(consumers),
                                                             options.telemetry_cpu);

  const daemon::RealtimeStatus thread = daemon::makeThreadRealtime(rt);
  report.realtime = thread.realtime;
  if (!thread.message.empty() || !thread.warning.empty()) {
    notes += (notes.empty() ? "" : "; ") + thread.message + thread.warning;
  }
  report.realtime_note = notes;
  if (!thread.ok) {
    telemetry->stop();
    report.error = thread.message;
    return report;
  }

  loop.run(stop);
  // Back to an ordinary thread for the statistics.
  sched_param normal{};
  (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);

  telemetry->stop();
  if (dds) {
    dds->finish(200'000'000);
    const telemetry::DdsPublisherCounters& c = dds->counters();
    report.dds_figures = {c.state_samples_written, c.state_samples_unread,
                          c.state_write_failures + c.lite_write_failures + c.event_write_failures +
                              c.health_write_failures,
                          c.events_written};
  }

  report.cycles = core->measured();
  report.warmup_cycles = core->warmupCycles();
  report.measured_s = static_cast<double>(report.cycles) / rate_hz;
  report.late_wakeups = loop.counters().late_wakeups - core->lateAtStart();
  report.missed_periods = loop.counters().missed_periods - core->missedAtStart();
  report.esc_stale_events = events.esc_stale;
  report.overrun_events = events.overruns;
  report.esc_timeouts = core->escTimeouts() - core->escTimeoutsAtStart();
  report.records_dropped = core->records().overflowCount();
  report.armed_throughout = core->armedThroughout();
  if (report.cycles == 0) {
    report.error = "the loop did not arm within the warm-up limit";
    return report;
  }
  const std::vector<Sample>& s = core->samples();
  const std::size_t n = report.cycles;
  report.lateness_ns = percentilesOfField(s, n, [](const Sample& x) { return x.lateness_ns; });
  report.cycle_ns = percentilesOfField(s, n, [](const Sample& x) { return x.cycle_ns; });
  report.stages.clear();
  for (std::size_t slot = 0; slot < kSlots; ++slot) {
    report.stages.push_back(
        {kSlotNames[slot], slot < kComputeStages ? StageKind::kCompute : StageKind::kIo,
         percentilesOfField(s, n, [slot](const Sample& x) { return x.stages[slot]; })});
  }
  report.stages.push_back(
      {"emulator", StageKind::kEmulator,
       percentilesOfField(s, n, [](const Sample& x) { return x.emulator_ns; })});
  report.ok = report.armed_throughout;
  if (!report.ok) {
    report.error = "the vehicle did not stay armed through the measurement";
  }
  return report;
}

}  // namespace qrecover::bench
