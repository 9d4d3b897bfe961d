#include "daemon/shell/Daemon.hpp"

#include <pthread.h>
#include <signal.h>
#include <syslog.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "can/SocketCanTransport.hpp"
#include "can/dronecan/ArmingStatus.hpp"
#include "can/dronecan/EscStatus.hpp"
#include "can/dronecan/NodeStatus.hpp"
#include "can/dronecan/RawCommand.hpp"
#include "can/esc/EscLink.hpp"
#include "can/esc/EscLinkFromConfig.hpp"
#include "daemon/command/CommandServer.hpp"
#include "daemon/command/StatusBoard.hpp"
#include "daemon/core/ImuPipeline.hpp"
#include "daemon/core/LoopCore.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "daemon/shell/CycleCsvRecorder.hpp"
#include "daemon/shell/FlightStateFile.hpp"
#include "daemon/shell/JournalLogger.hpp"
#include "daemon/shell/MonotonicClock.hpp"
#include "daemon/shell/RealtimeLoop.hpp"
#include "daemon/shell/RealtimeSetup.hpp"
#include "daemon/shell/RingSink.hpp"
#include "daemon/shell/ServiceSupervisor.hpp"
#include "daemon/shell/TelemetryThread.hpp"
#include "spi/SpidevBus.hpp"
#include "telemetry/DdsTelemetry.hpp"

namespace qrecover::daemon {
namespace {

// Commands queued between the socket thread and the loop: a person types
// them; 64 is far more than a cycle could see.
constexpr std::size_t kCommandRingCapacity = 64;

class StatusBoardFeed final : public RecordConsumer {
 public:
  explicit StatusBoardFeed(StatusBoard& board) : board_(board) {}
  void consume(const Record& record) override { board_.update(record); }

 private:
  StatusBoard& board_;
};

RealtimeOptions realtimeOptionsFrom(const config::Config& config) {
  RealtimeOptions options;
  options.priority = config.loop.priority;
  options.cpu = config.loop.cpu;
  options.allow_non_realtime = config.loop.allow_non_realtime;
  return options;
}

// SIGTERM, SIGINT and SIGHUP (a closed terminal, a `kill -HUP`) are blocked in every thread and
// taken by sigwait on the main thread: no handler runs inside the loop, and each ends it with
// zeros, then DISARMED. SIGPIPE is ignored: a write to a closed pipe or socket (stderr, a
// command client gone) fails with EPIPE instead of killing the flight daemon.
sigset_t blockStopSignals() {
  std::signal(SIGPIPE, SIG_IGN);
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  sigaddset(&set, SIGHUP);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
  return set;
}

// $RUNTIME_DIRECTORY (systemd's RuntimeDirectory=qrecoverd), "" outside systemd: only a service
// restarted by systemd resumes in flight.
std::string runtimeDirectory() {
  const char* directories = std::getenv("RUNTIME_DIRECTORY");
  if (directories == nullptr || *directories == '\0') {
    return "";
  }
  return std::string(directories).substr(0, std::string(directories).find(':'));
}

// The predecessor's state file, read (and removed: it is used once) before anything slow.
ResumeDecision decideResume(const std::string& directory, std::int64_t max_age_ns) {
  if (directory.empty()) {
    return {};
  }
  ResumeDecision decision = takePredecessorFlightState(
      directory + "/flight-state", directory + "/resumed", monotonicNowNs(), max_age_ns);
  if (!decision.message.empty()) {
    logMessage(decision.priority, decision.message);
  }
  return decision;
}

}  // namespace

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

int runDaemon(const config::Config& config, const DaemonOptions& options) {
  const TestFaults& faults = options.faults;
  const sigset_t stop_signals = blockStopSignals();
  const std::string runtime_directory = runtimeDirectory();
  const std::int64_t resume_within_ns =
      faults.resume_within_ns > 0 ? faults.resume_within_ns : kFlightStateMaxAgeNs;
  const ResumeDecision decision = decideResume(runtime_directory, resume_within_ns);
  const std::optional<FlightState>& resume = decision.state;
  LoopCoreConfig core_config = loopCoreConfigFrom(config);
  core_config.resume_window_ns = resume_within_ns;
  ServiceSupervisor supervisor(
      {.flight_state_path = runtime_directory.empty() ? "" : runtime_directory + "/flight-state",
       .hover_thrust_n = core_config.hover_thrust_n});
  const RealtimeOptions rt_options = realtimeOptionsFrom(config);
  // The IDLING -> RECOVERY guard: a missing or corrupted table, or one computed for other gains
  // or another airframe than this config, and the daemon does not start (it could not arm).
  // Checked first, before any device is opened.
  const StartGuardLoad guard = loadStartGuard(config, options.config_path);
  if (!guard.error.empty()) {
    logMessage(LOG_ERR, guard.error + "; refusing to start");
    return 1;
  }
  core_config.guard = guard.table.get();
  const RealtimeStatus memory = lockProcessMemory(rt_options);
  if (!memory.ok) {
    logMessage(LOG_ERR, "cannot lock memory (" + memory.message +
                            "); refusing to start (loop.allow_non_realtime = false)");
    return 1;
  }
  if (!memory.warning.empty()) {
    logMessage(LOG_WARNING, memory.warning);
  }
  if (const std::string latency = holdCpuWakeupLatency(0); !latency.empty()) {
    logMessage(LOG_WARNING, latency);
  }

  std::string error;
  auto transport = can::SocketCanTransport::open(config.can.interface, {}, &error);
  if (!transport) {
    logMessage(LOG_ERR, "cannot open the ESC bus: " + error);
    return 1;
  }
  const std::array<std::uint16_t, 4> wanted{dronecan::EscStatus::kDescriptor.data_type_id,
                                            dronecan::NodeStatus::kDescriptor.data_type_id,
                                            dronecan::RawCommand::kDescriptor.data_type_id,
                                            dronecan::ArmingStatus::kDescriptor.data_type_id};
  transport->setDataTypeFilter(wanted);
  can::EscLink esc(*transport, can::escLinkConfigFrom(config));

  // A missing or misconfigured IMU device is fatal at start (systemd restarts the service); a
  // sensor that misbehaves later is the driver's to reset, and arming waits for it.
  auto imu_bus = spi::SpidevBus::open(config.imu.spi_device, config.imu.spi_mode,
                                      static_cast<std::uint32_t>(config.imu.spi_speed_hz), &error);
  if (!imu_bus) {
    logMessage(LOG_ERR, "cannot open the IMU: " + error);
    return 1;
  }
  ImuPipeline imu(*imu_bus, imuPipelineConfigFrom(config));
  if (resume) {
    // In the air the vehicle is never at rest: no gyro bias window, the predecessor's estimate.
    const auto& q = resume->attitude_wxyz;
    const auto& b = resume->gyro_bias_rad_s;
    imu.seed(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), Eigen::Vector3d(b[0], b[1], b[2]));
  }

  std::unique_ptr<std::FILE, FileCloser> record_file;
  std::unique_ptr<CycleCsvRecorder> recorder;
  if (!options.record_path.empty()) {
    record_file.reset(std::fopen(options.record_path.c_str(), "w"));
    if (!record_file) {
      logMessage(LOG_ERR, "cannot write the record file " + options.record_path);
      return 1;
    }
    recorder = std::make_unique<CycleCsvRecorder>(record_file.get());
  }

  rt::SpscRing<Command> commands(kCommandRingCapacity);
  rt::SpscRing<Record> records(config.loop.ring_capacity);
  RingSink sink(records);
  MonotonicClock clock;
  LoopCore core(core_config, clock, imu, esc, commands, sink);
  if (resume) {
    (void)commands.tryPush(Command{.kind = decision.command});
  }

  const std::int64_t period_ns = 1'000'000'000LL / config.loop.rate_hz;
  RealtimeLoop<LoopCore> loop(core, period_ns, faults);

  StatusBoard board;
  StatusBoardFeed board_feed(board);
  JournalLogger journal;
  std::vector<RecordConsumer*> consumers{&journal, &board_feed};
  if (recorder) {
    consumers.push_back(recorder.get());
  }
  // DDS starts on the telemetry thread and is never fatal: the loop flies without it, and it
  // tries again while Cyclone refuses (telemetry/DdsTelemetry.hpp).
  std::unique_ptr<telemetry::DdsTelemetry> dds;
  if (config.dds.enabled) {
    telemetry::DdsPublisherOptions dds_options = telemetry::ddsPublisherOptionsFrom(config);
    dds_options.config_path = options.config_path;
    dds_options.config_hash = telemetry::configFileHash(options.config_path);
    dds_options.ring_dropped = [&records] { return records.overflowCount(); };
    // Written by the loop thread before its first record; read after one arrived.
    dds_options.first_deadline_ns = [&loop] { return loop.counters().first_deadline_ns; };
    board.setTelemetry(TelemetryStatus::kStarting);
    dds = std::make_unique<telemetry::DdsTelemetry>(
        dds_options, [&board](bool up, std::uint32_t failures, const std::string& why) {
          board.setTelemetry(up ? TelemetryStatus::kUp : TelemetryStatus::kDown);
          if (!up) {
            logMessage(LOG_WARNING, "cannot start DDS telemetry (" + why +
                                        "): flying without it, trying again every few seconds");
          } else if (failures > 0) {
            logMessage(LOG_NOTICE,
                       "DDS telemetry up after " + std::to_string(failures) + " failed starts");
          }
        });
    consumers.push_back(dds.get());
  }
  TelemetryThread telemetry(records, std::move(consumers), config.loop.telemetry_cpu);
  CommandServer server(config.command, commands, board);
  try {
    server.start();
  } catch (const std::exception& e) {
    logMessage(LOG_ERR, std::string("cannot open the command socket: ") + e.what());
    return 1;
  }

  std::atomic<bool> stop{false};
  std::atomic<int> loop_status{0};
  std::thread loop_thread([&] {
    const RealtimeStatus rt = makeThreadRealtime(rt_options);
    if (!rt.message.empty()) {
      logMessage(rt.ok ? LOG_WARNING : LOG_ERR, rt.message);
    }
    if (!rt.ok) {
      logMessage(LOG_ERR,
                 "no SCHED_FIFO; refusing to run the loop (loop.allow_non_realtime = false)");
      loop_status.store(1);
      core.shutdown();
      kill(getpid(), SIGTERM);  // wake the main thread's sigwait
      return;
    }
    loop.run(stop);
  });
  supervisor.watch({.progress =
                        [&loop] {
                          return LoopProgress{.cycles = loop.cycles(),
                                              .late_wakeups = loop.lateWakeups(),
                                              .missed_periods = loop.missedPeriods()};
                        },
                    .latest = [&board]() -> std::optional<CycleRecord> {
                      const auto latest = board.latest();
                      return latest ? std::optional<CycleRecord>(latest->cycle) : std::nullopt;
                    }});
  logMessage(LOG_INFO, "running on " + config.can.interface + " at " +
                           std::to_string(config.loop.rate_hz) + " Hz, IMU " +
                           config.imu.spi_device + ", command socket " +
                           config.command.socket_path);

  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  logMessage(LOG_INFO, std::string("stopping on SIG") + sigabbrev_np(signal_number) +
                           ": zero commands, then DISARMED");
  supervisor.stopping();
  stop.store(true);
  loop_thread.join();
  supervisor.stop();
  server.stop();
  telemetry.stop();
  if (dds) {
    dds->finish();
  }
  logMessage(LOG_INFO,
             "stopped after " + std::to_string(loop.counters().cycles) + " cycles: late wake-ups " +
                 std::to_string(loop.counters().late_wakeups) + ", missed periods " +
                 std::to_string(loop.counters().missed_periods) + " (" +
                 std::to_string(loop.counters().missed_before_last_wake) +
                 " before the last cycle), records dropped " +
                 std::to_string(records.overflowCount()) + ", first deadline " +
                 std::to_string(loop.counters().first_deadline_ns) + " ns, lateness last " +
                 std::to_string(loop.counters().last_lateness_ns) + " ns, send offset last " +
                 std::to_string(core.lastSendOffsetNs()) + " ns, max " +
                 std::to_string(loop.counters().max_lateness_ns) + " ns, silent while listening " +
                 std::to_string(core.silentCycles()) + " cycles");
  return loop_status.load();
}

}  // namespace qrecover::daemon
