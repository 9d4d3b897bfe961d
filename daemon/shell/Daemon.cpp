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
#include "daemon/shell/FlightStateFile.hpp"
#include "daemon/shell/JournalLogger.hpp"
#include "daemon/shell/ServiceSupervisor.hpp"
#include "realtime/MonotonicClock.hpp"
#include "realtime/RealtimeLoop.hpp"
#include "realtime/RealtimeSetup.hpp"
#include "realtime/RingSink.hpp"
#include "realtime/TelemetryThread.hpp"
#include "records/CycleCsvRecorder.hpp"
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

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

// --record FILE: the loop's records as CSV, written on the telemetry thread.
struct CsvRecording {
  std::unique_ptr<std::FILE, FileCloser> file;
  std::unique_ptr<CycleCsvRecorder> recorder;
};

// Before any device is opened: the IDLING -> RECOVERY guard (a missing or corrupted table, or one
// computed for other gains or another airframe than this config, and the daemon does not start:
// it could not arm), then locked memory and the CPU's wake-up latency. False: refuse to start.
bool prepareProcess(const config::Config& config, const DaemonOptions& options,
                    const RealtimeOptions& rt_options, StartGuardLoad& guard) {
  guard = loadStartGuard(config, options.config_path);
  if (!guard.error.empty()) {
    logMessage(LOG_ERR, guard.error + "; refusing to start");
    return false;
  }
  const RealtimeStatus memory = lockProcessMemory(rt_options);
  if (!memory.ok) {
    logMessage(LOG_ERR, "cannot lock memory (" + memory.message +
                            "); refusing to start (loop.allow_non_realtime = false)");
    return false;
  }
  if (!memory.warning.empty()) {
    logMessage(LOG_WARNING, memory.warning);
  }
  if (const std::string latency = holdCpuWakeupLatency(0); !latency.empty()) {
    logMessage(LOG_WARNING, latency);
  }
  return true;
}

// The ESC bus, receiving only the four types the link reads; empty (logged) if it cannot open.
std::optional<can::SocketCanTransport> openEscBus(const config::Config& config) {
  std::string error;
  auto transport = can::SocketCanTransport::open(config.can.interface, {}, &error);
  if (!transport) {
    logMessage(LOG_ERR, "cannot open the ESC bus: " + error);
    return std::nullopt;
  }
  const std::array<std::uint16_t, 4> wanted{dronecan::EscStatus::kDescriptor.data_type_id,
                                            dronecan::NodeStatus::kDescriptor.data_type_id,
                                            dronecan::RawCommand::kDescriptor.data_type_id,
                                            dronecan::ArmingStatus::kDescriptor.data_type_id};
  transport->setDataTypeFilter(wanted);
  return transport;
}

// A missing or misconfigured IMU device is fatal at start (systemd restarts the service); a
// sensor that misbehaves later is the driver's to reset, and arming waits for it.
std::optional<spi::SpidevBus> openImuBus(const config::Config& config) {
  std::string error;
  auto bus = spi::SpidevBus::open(config.imu.spi_device, config.imu.spi_mode,
                                  static_cast<std::uint32_t>(config.imu.spi_speed_hz), &error);
  if (!bus) {
    logMessage(LOG_ERR, "cannot open the IMU: " + error);
  }
  return bus;
}

// In the air the vehicle is never at rest: no gyro bias window, the predecessor's estimate.
void seedFromPredecessor(ImuPipeline& imu, const FlightState& state) {
  const auto& q = state.attitude_wxyz;
  const auto& b = state.gyro_bias_rad_s;
  imu.seed(Eigen::Quaterniond(q[0], q[1], q[2], q[3]), Eigen::Vector3d(b[0], b[1], b[2]));
}

// Nothing to record without --record; empty if the file cannot be written.
std::optional<CsvRecording> openRecording(const std::string& path) {
  CsvRecording recording;
  if (path.empty()) {
    return recording;
  }
  recording.file.reset(std::fopen(path.c_str(), "w"));
  if (!recording.file) {
    logMessage(LOG_ERR, "cannot write the record file " + path);
    return std::nullopt;
  }
  recording.recorder = std::make_unique<CycleCsvRecorder>(recording.file.get());
  return recording;
}

// DDS starts on the telemetry thread and is never fatal: the loop flies without it, and it tries
// again while Cyclone refuses (telemetry/DdsTelemetry.hpp). Null when dds.enabled is false.
std::unique_ptr<telemetry::DdsTelemetry> makeDdsTelemetry(const config::Config& config,
                                                          const DaemonOptions& options,
                                                          const rt::SpscRing<Record>& records,
                                                          const RealtimeLoop<LoopCore>& loop,
                                                          StatusBoard& board) {
  if (!config.dds.enabled) {
    return nullptr;
  }
  telemetry::DdsPublisherOptions dds_options = telemetry::ddsPublisherOptionsFrom(config);
  dds_options.config_path = options.config_path;
  dds_options.config_hash = telemetry::configFileHash(options.config_path);
  dds_options.ring_dropped = [&records] { return records.overflowCount(); };
  // Written by the loop thread before its first record; read after one arrived.
  dds_options.first_deadline_ns = [&loop] { return loop.counters().first_deadline_ns; };
  board.setTelemetry(TelemetryStatus::kStarting);
  return std::make_unique<telemetry::DdsTelemetry>(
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
}

// The loop's thread: SCHED_FIFO or, unless allowed, no loop at all (status 1, and the main
// thread's sigwait is woken to stop the daemon).
std::thread startLoopThread(const RealtimeOptions& rt_options, RealtimeLoop<LoopCore>& loop,
                            LoopCore& core, std::atomic<bool>& stop,
                            std::atomic<int>& loop_status) {
  return std::thread([&rt_options, &loop, &core, &stop, &loop_status] {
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
}

// The watchdog's view of the loop: its progress counters and the latest cycle record.
void watchLoop(ServiceSupervisor& supervisor, const RealtimeLoop<LoopCore>& loop,
               const StatusBoard& board) {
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
}

// The journal's last line: the loop's accounting over the whole run.
std::string stopSummary(const RealtimeLoop<LoopCore>& loop, const rt::SpscRing<Record>& records,
                        const LoopCore& core) {
  const auto& c = loop.counters();
  return "stopped after " + std::to_string(c.cycles) + " cycles: late wake-ups " +
         std::to_string(c.late_wakeups) + ", missed periods " + std::to_string(c.missed_periods) +
         " (" + std::to_string(c.missed_before_last_wake) +
         " before the last cycle), records dropped " + std::to_string(records.overflowCount()) +
         ", first deadline " + std::to_string(c.first_deadline_ns) + " ns, lateness last " +
         std::to_string(c.last_lateness_ns) + " ns, send offset last " +
         std::to_string(core.lastSendOffsetNs()) + " ns, max " + std::to_string(c.max_lateness_ns) +
         " ns, silent while listening " + std::to_string(core.silentCycles()) + " cycles";
}

}  // namespace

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
  StartGuardLoad guard;
  if (!prepareProcess(config, options, rt_options, guard)) {
    return 1;
  }
  core_config.guard = guard.table.get();

  auto transport = openEscBus(config);
  if (!transport) {
    return 1;
  }
  can::EscLink esc(*transport, can::escLinkConfigFrom(config));
  auto imu_bus = openImuBus(config);
  if (!imu_bus) {
    return 1;
  }
  ImuPipeline imu(*imu_bus, imuPipelineConfigFrom(config));
  if (resume) {
    seedFromPredecessor(imu, *resume);
  }
  auto recording = openRecording(options.record_path);
  if (!recording) {
    return 1;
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
  if (recording->recorder) {
    consumers.push_back(recording->recorder.get());
  }
  const std::unique_ptr<telemetry::DdsTelemetry> dds =
      makeDdsTelemetry(config, options, records, loop, board);
  if (dds) {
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
  std::thread loop_thread = startLoopThread(rt_options, loop, core, stop, loop_status);
  watchLoop(supervisor, loop, board);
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
  logMessage(LOG_INFO, stopSummary(loop, records, core));
  return loop_status.load();
}

}  // namespace qrecover::daemon
