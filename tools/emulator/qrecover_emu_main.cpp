// qrecover-emu: the vehicle for the hardware-in-the-loop tests of qrecoverd: its four DroneCAN
// ESCs on a SocketCAN interface and its ICM-42688-P as a spidev device (CUSE), driven by the plant
// of a scenario. See emuUsage() for the command line.
//
// One socket serves all four ESCs; every cycle (1 kHz, absolute deadlines on CLOCK_MONOTONIC)
// brings the plant up to now, reads the frames that arrived, steps the ESC models (which report
// the plant's motors) and sends the telemetry that is due. The CUSE server's thread brings the
// plant up to the time of each SPI transfer itself, under the same mutex.
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "can/SocketCanTransport.hpp"
#include "can/dronecan/ArmingStatus.hpp"
#include "can/dronecan/RawCommand.hpp"
#include "config/ConfigReport.hpp"
#include "tools/emulator/EmuCanFaults.hpp"
#include "tools/emulator/EmuOptions.hpp"
#include "tools/emulator/EscBank.hpp"
#include "tools/emulator/FaultInjector.hpp"
#include "tools/emulator/TraceWriter.hpp"
#include "tools/emulator/VehicleEmulator.hpp"
#include "tools/emulator/imu/CuseSpidev.hpp"
#include "tools/plant/GroundTruthCsv.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace {

using qrecover::emu::EmulatedEsc;
using qrecover::emu::EmulatedEscConfig;
using qrecover::emu::EscBank;

constexpr std::int64_t kPeriodNs = 1'000'000;  // 1 kHz
constexpr std::int64_t kNsPerS = 1'000'000'000;
// Further behind than this, the schedule restarts from now instead of catching up in a burst.
constexpr std::int64_t kResyncAfterNs = 10 * kPeriodNs;

volatile std::sig_atomic_t g_stop = 0;

void onSignal(int) {
  g_stop = 1;
}

void installSignalHandlers() {
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;  // no SA_RESTART: the sleep returns EINTR at once
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGINT, &action, nullptr);
}

std::int64_t monotonicNs() {
  timespec now{};
  clock_gettime(CLOCK_MONOTONIC, &now);
  return std::int64_t{now.tv_sec} * kNsPerS + now.tv_nsec;
}

void sleepUntil(std::int64_t deadline_ns) {
  const timespec deadline{.tv_sec = static_cast<time_t>(deadline_ns / kNsPerS),
                          .tv_nsec = static_cast<long>(deadline_ns % kNsPerS)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, nullptr) == EINTR) {
    if (g_stop != 0) {
      return;
    }
  }
}

std::array<EmulatedEscConfig, EscBank::kEscCount> escConfigs(const qrecover::config::Config& config,
                                                             bool resume_after_timeout) {
  std::array<EmulatedEscConfig, EscBank::kEscCount> configs{};
  for (std::size_t motor = 0; motor < configs.size(); ++motor) {
    configs[motor].node_id = static_cast<std::uint8_t>(config.esc.node_ids[motor]);
    configs[motor].esc_index = static_cast<std::uint8_t>(config.esc.esc_index[motor]);
    configs[motor].require_zero_after_timeout = !resume_after_timeout;
  }
  return configs;
}

const char* yesNo(bool value) {
  return value ? "yes" : "no";
}

void printState(const EmulatedEsc& esc) {
  std::printf("qrecover-emu: esc node %u index %u: armed %s, enabled %s, output %d, rpm %.0f\n",
              unsigned{esc.config().node_id}, unsigned{esc.config().esc_index}, yesNo(esc.armed()),
              yesNo(esc.enabled()), int{esc.outputCommand()}, esc.speedRpm());
}

struct LoopStats {
  std::uint64_t cycles = 0;
  std::uint64_t late_cycles = 0;               // woke a whole period or more after the deadline
  std::int64_t max_lateness_in_flight_ns = 0;  // after the release
  std::uint64_t resyncs = 0;
  std::int64_t max_lateness_ns = 0;
};

void printSummary(const EscBank& bank, const qrecover::can::TransportCounters& transport,
                  const LoopStats& loop) {
  std::printf(
      "qrecover-emu: summary: %llu cycles, %llu late (max %.3f ms), %llu resyncs; frames sent "
      "%llu, received %llu, tx dropped %llu, tx errors %llu, rx kernel drops %llu\n",
      static_cast<unsigned long long>(loop.cycles),
      static_cast<unsigned long long>(loop.late_cycles),
      static_cast<double>(loop.max_lateness_ns) / 1e6,
      static_cast<unsigned long long>(loop.resyncs),
      static_cast<unsigned long long>(transport.frames_sent),
      static_cast<unsigned long long>(transport.frames_received),
      static_cast<unsigned long long>(transport.tx_dropped_queue_full),
      static_cast<unsigned long long>(transport.tx_errors),
      static_cast<unsigned long long>(transport.rx_kernel_drops));
  for (std::size_t i = 0; i < EscBank::kEscCount; ++i) {
    const EmulatedEsc& esc = bank.esc(i);
    const auto& c = esc.counters();
    printState(esc);
    std::printf(
        "qrecover-emu:   commands %llu (negative %llu, rejected disarmed %llu, before zero "
        "%llu, without slot %llu), arming %llu, timeouts %llu, status sent %llu, node status "
        "sent %llu, send failures %llu\n",
        static_cast<unsigned long long>(c.commands_for_us),
        static_cast<unsigned long long>(c.negative_commands),
        static_cast<unsigned long long>(c.rejected_disarmed),
        static_cast<unsigned long long>(c.rejected_before_zero),
        static_cast<unsigned long long>(c.commands_without_slot),
        static_cast<unsigned long long>(c.arming_status),
        static_cast<unsigned long long>(c.timeouts), static_cast<unsigned long long>(c.status_sent),
        static_cast<unsigned long long>(c.node_status_sent),
        static_cast<unsigned long long>(c.send_failures));
  }
}

struct FileCloser {
  void operator()(std::FILE* file) const { std::fclose(file); }
};

// Without --scenario: level and still on the ground, motors stopped until the daemon spins them
// (the kinematic hover mode, pinned where it stands).
qrecover::plant::Scenario restScenario() {
  qrecover::plant::Scenario scenario;
  scenario.source = "(at rest)";
  scenario.mode = qrecover::plant::RunMode::kHover;
  scenario.position_m = Eigen::Vector3d::Zero();
  scenario.hover_command = false;
  scenario.command = 0.0;
  return scenario;
}

// The IMU as qrecoverd's configuration has it: the data rate it will program, and the mounting
// (the same keys the daemon's calibration reads, so both sides agree on the sensor's axes).
void applyImuConfig(const qrecover::config::Config& config, qrecover::plant::Scenario& scenario) {
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  scenario.imu.odr_hz = config.imu.odr_hz;
  scenario.imu.body_from_sensor =
      qrecover::plant::quaternionFromEuler(config.imu.rotation_deg[0] * kDegToRad,
                                           config.imu.rotation_deg[1] * kDegToRad,
                                           config.imu.rotation_deg[2] * kDegToRad)
          .toRotationMatrix();
  scenario.imu.lever_arm_body_m = {config.imu.lever_arm_m[0], config.imu.lever_arm_m[1],
                                   config.imu.lever_arm_m[2]};
}

// CUSE creates its node directly under /dev.
std::optional<std::string> cuseNameOf(const std::string& device) {
  const std::string prefix = "/dev/";
  if (device.rfind(prefix, 0) != 0 || device.find('/', prefix.size()) != std::string::npos) {
    return std::nullopt;
  }
  return device.substr(prefix.size());
}

void printImuSummary(const qrecover::emu::VehicleEmulator& vehicle,
                     const qrecover::emu::CuseSpidev* cuse) {
  const auto& m = vehicle.imuRegisters().counters();
  std::printf(
      "qrecover-emu: imu: samples pushed %llu, FIFO packets written %llu, dropped (overflow) %llu, "
      "flushed %llu, left in the FIFO %llu, resets %llu, transfers %llu\n",
      static_cast<unsigned long long>(vehicle.samplesPushed()),
      static_cast<unsigned long long>(m.packets_written),
      static_cast<unsigned long long>(m.packets_dropped),
      static_cast<unsigned long long>(m.packets_flushed),
      static_cast<unsigned long long>(vehicle.imuRegisters().fifoCountBytes() /
                                      qrecover::spi::icm42688::kPacket3Bytes),
      static_cast<unsigned long long>(m.resets), static_cast<unsigned long long>(m.transfers));
  if (cuse != nullptr) {
    const auto c = cuse->counters();
    std::printf(
        "qrecover-emu: spidev %s: messages %llu, transfers %llu, errors %llu, rejected %llu\n",
        cuse->devicePath().c_str(), static_cast<unsigned long long>(c.messages),
        static_cast<unsigned long long>(c.transfers), static_cast<unsigned long long>(c.errors),
        static_cast<unsigned long long>(c.rejected));
  }
}

// When the vehicle is released (after --hold) and when the run stops: --duration, else the
// scenario's run time after the release, else only on a signal.
struct RunWindow {
  std::int64_t hold_ns = 0;
  bool timed = false;  // false: until a signal
  std::int64_t duration_ns = 0;
  std::int64_t release_ns = 0;
  std::int64_t stop_ns = INT64_MAX;

  void releaseAt(std::int64_t release) {
    release_ns = release;
    stop_ns = timed ? release_ns + duration_ns : INT64_MAX;
  }
};

RunWindow runWindow(const qrecover::emu::EmuOptions& options,
                    const qrecover::plant::Scenario& scenario, std::int64_t start_ns) {
  const double duration_s = options.duration_s > 0.0         ? options.duration_s
                            : !options.scenario_path.empty() ? scenario.duration_s
                                                             : 0.0;
  RunWindow window;
  window.hold_ns = static_cast<std::int64_t>(options.hold_s * static_cast<double>(kNsPerS));
  window.timed = duration_s > 0.0;
  window.duration_ns = static_cast<std::int64_t>(duration_s * static_cast<double>(kNsPerS));
  window.releaseAt(start_ns + window.hold_ns);
  return window;
}

// What the 1 kHz cycle drives; everything is owned by runEmulator().
struct EmulatorParts {
  qrecover::can::SocketCanTransport& transport;
  qrecover::emu::CuseSpidev* cuse;  // null with --no-imu
  std::mutex& vehicle_mutex;        // the CUSE server's thread advances the vehicle too
  qrecover::emu::VehicleEmulator& vehicle;
  qrecover::plant::ScenarioPlant& plant;
  EscBank& bank;
  qrecover::emu::FaultInjector& faults;
  qrecover::emu::EmuCanFaults& can_faults;
  qrecover::plant::GroundTruthCsv* truth;  // null without --truth
  qrecover::emu::TraceWriter* trace;       // null without --trace
  const std::string& interface;
  bool log_status;
};

// The emulator's cycle at absolute 1 kHz deadlines, until the window ends or a signal comes.
class CycleLoop {
 public:
  CycleLoop(EmulatorParts parts, RunWindow window, std::int64_t start_ns)
      : parts_(parts), window_(window), deadline_ns_(start_ns), next_log_ns_(start_ns + kNsPerS) {}

  LoopStats run() {
    while (g_stop == 0) {
      const std::int64_t now_ns = monotonicNs();
      if (now_ns >= window_.stop_ns) {
        break;
      }
      if (!ready_) {
        becomeReadyIfUp(now_ns);
      }
      stepVehicleAndEscs(now_ns);
      logStatusIfDue(now_ns);
      waitForNextDeadline();
    }
    return stats_;
  }

 private:
  // Ready once the bus is up and the IMU's device node exists (udev/devtmpfs create it a moment
  // after CUSE's init reply; a daemon started on "ready" must find it).
  void becomeReadyIfUp(std::int64_t now_ns) {
    qrecover::emu::CuseSpidev* cuse = parts_.cuse;
    if (!parts_.transport.linkUp() ||
        (cuse != nullptr && access(cuse->devicePath().c_str(), F_OK) != 0)) {
      return;
    }
    if (cuse != nullptr) {
      std::printf("qrecover-emu: imu on %s\n", cuse->devicePath().c_str());
    }
    std::printf("qrecover-emu: ready on %s\n", parts_.interface.c_str());
    std::fflush(stdout);
    ready_ = true;
    if (window_.hold_ns > 0) {
      // The hold counts from here: a loaded machine may take long to create the IMU's node, and
      // the daemon can only start now.
      window_.releaseAt(now_ns + window_.hold_ns);
      parts_.faults.setRelease(window_.release_ns);
      const std::lock_guard lock(parts_.vehicle_mutex);
      parts_.vehicle.holdUntil(window_.release_ns);
    }
  }

  void stepVehicleAndEscs(std::int64_t now_ns) {
    advanceVehicle(now_ns);
    parts_.bank.step(now_ns);
    {
      const std::lock_guard lock(parts_.vehicle_mutex);
      parts_.vehicle.takeEscOutputs(parts_.bank);
    }
    ++stats_.cycles;
    if (parts_.trace != nullptr) {
      parts_.trace->flush();
    }
  }

  // The plant up to now under the ESCs' last outputs, the faults due; the ESCs then report its
  // motors.
  void advanceVehicle(std::int64_t now_ns) {
    const std::lock_guard lock(parts_.vehicle_mutex);
    parts_.vehicle.advanceTo(now_ns);
    injectFaultsDue(now_ns);
    parts_.vehicle.reportRotorsTo(parts_.bank);
    if (parts_.truth != nullptr) {
      parts_.truth->writeIfDue(now_ns, parts_.vehicle.quadrotor());
    }
  }

  void injectFaultsDue(std::int64_t now_ns) {
    qrecover::emu::FaultInjector& faults = parts_.faults;
    const std::size_t skipped_before = faults.skipped();
    if (faults.apply(now_ns, parts_.bank, parts_.vehicle.imuRegisters(), parts_.plant.quadrotor(),
                     &parts_.can_faults) > 0) {
      std::printf(
          "qrecover-emu: fault %zu of %zu %s\n", faults.applied(), faults.total(),
          faults.skipped() > skipped_before ? "not played here (the daemon's side)" : "injected");
      std::fflush(stdout);
    }
  }

  void logStatusIfDue(std::int64_t now_ns) {
    if (!parts_.log_status || now_ns < next_log_ns_) {
      return;
    }
    next_log_ns_ += kNsPerS;
    for (std::size_t i = 0; i < EscBank::kEscCount; ++i) {
      printState(parts_.bank.esc(i));
    }
    std::fflush(stdout);
  }

  void waitForNextDeadline() {
    deadline_ns_ += kPeriodNs;
    sleepUntil(deadline_ns_);
    const std::int64_t lateness_ns = monotonicNs() - deadline_ns_;
    stats_.max_lateness_ns = std::max(stats_.max_lateness_ns, lateness_ns);
    if (deadline_ns_ >= window_.release_ns) {
      stats_.max_lateness_in_flight_ns = std::max(stats_.max_lateness_in_flight_ns, lateness_ns);
    }
    if (lateness_ns >= kPeriodNs) {
      ++stats_.late_cycles;
    }
    if (lateness_ns >= kResyncAfterNs) {
      ++stats_.resyncs;
      deadline_ns_ = monotonicNs();
    }
  }

  EmulatorParts parts_;
  RunWindow window_;
  LoopStats stats_;
  bool ready_ = false;
  std::int64_t deadline_ns_;
  std::int64_t next_log_ns_;
};

std::optional<qrecover::plant::Scenario> loadScenarioOrReport(const std::string& path) {
  if (path.empty()) {
    return restScenario();
  }
  try {
    return qrecover::plant::loadScenario(path);
  } catch (const qrecover::plant::ScenarioError& e) {
    for (const std::string& message : e.messages()) {
      std::fprintf(stderr, "qrecover-emu: %s\n", message.c_str());
    }
    return std::nullopt;
  }
}

using FilePtr = std::unique_ptr<std::FILE, FileCloser>;

// Opens `path` for writing unless it is empty (the output was not asked for).
bool openOutput(const std::string& path, FilePtr& file) {
  if (path.empty()) {
    return true;
  }
  file.reset(std::fopen(path.c_str(), "w"));
  if (!file) {
    std::fprintf(stderr, "qrecover-emu: cannot write %s\n", path.c_str());
  }
  return file != nullptr;
}

std::optional<qrecover::can::SocketCanTransport> openBus(const std::string& interface) {
  std::string error;
  std::optional<qrecover::can::SocketCanTransport> transport =
      qrecover::can::SocketCanTransport::open(interface, {}, &error);
  if (!transport) {
    std::fprintf(stderr, "qrecover-emu: %s\n", error.c_str());
    return std::nullopt;
  }
  // An AM32 ESC takes nothing else; the filter spares the loop everyone else's traffic.
  const std::array<std::uint16_t, 2> wanted{qrecover::dronecan::RawCommand::kDataTypeId,
                                            qrecover::dronecan::ArmingStatus::kDataTypeId};
  if (!transport->setDataTypeFilter(wanted)) {
    std::fprintf(stderr, "qrecover-emu: cannot set the receive filter on %s\n", interface.c_str());
    return std::nullopt;
  }
  return transport;
}

// The IMU as /dev/<name> (CUSE), or null with the reason printed.
std::unique_ptr<qrecover::emu::CuseSpidev> serveImu(const qrecover::config::Config& config,
                                                    qrecover::spi::SpiBus& imu_bus) {
  const std::optional<std::string> name = cuseNameOf(config.imu.spi_device);
  if (!name) {
    std::fprintf(stderr,
                 "qrecover-emu: imu.spi_device = %s: the emulated device must sit directly "
                 "under /dev (CUSE creates /dev/<name>)\n",
                 config.imu.spi_device.c_str());
    return nullptr;
  }
  std::string error;
  std::unique_ptr<qrecover::emu::CuseSpidev> cuse =
      qrecover::emu::CuseSpidev::start(*name, imu_bus, &error);
  if (!cuse) {
    std::fprintf(stderr, "qrecover-emu: cannot serve the IMU: %s\n", error.c_str());
    return nullptr;
  }
  // On the daemon's loop CPU a transfer is a local hand-over (the loop sleeps in the ioctl while
  // the server runs); across CPUs each of its three FUSE round trips waits for the other CPU to
  // wake, which under QEMU's software emulation costs milliseconds.
  if (config.loop.cpu >= 0 && !cuse->pinServerThread(config.loop.cpu, &error)) {
    std::fprintf(stderr, "qrecover-emu: warning: %s\n", error.c_str());
  }
  return cuse;
}

void traceStart(qrecover::emu::TraceWriter& trace, const EscBank& bank, std::int64_t start_ns) {
  for (std::size_t i = 0; i < EscBank::kEscCount; ++i) {
    trace.write(bank.esc(i), start_ns, 0, "start");
  }
  trace.flush();
}

// The plant itself always advances to the true time (and to every SPI transfer's), but an emulator
// that fell behind picked up the ESC commands late and sent their telemetry late: the run's figures
// would not be the vehicle's. A test retries such a run.
void printValidity(const LoopStats& loop) {
  constexpr std::int64_t kValidLatenessNs = 20'000'000;
  const double behind_ms = static_cast<double>(loop.max_lateness_in_flight_ns) / 1e6;
  if (loop.max_lateness_in_flight_ns > kValidLatenessNs) {
    std::printf("qrecover-emu: run invalid: fell behind by %.1f ms after the release\n", behind_ms);
  } else {
    std::printf("qrecover-emu: run valid: at most %.1f ms behind after the release\n", behind_ms);
  }
}

void printCanFaults(const qrecover::emu::EmuCanFaults& can_faults) {
  const qrecover::emu::EmuCanFaultCounters injected = can_faults.counters();
  std::printf(
      "qrecover-emu: can faults: error frames sent %llu (failed %llu), link changes %llu, flood "
      "frames sent %llu (refused, queue full: %llu)\n",
      static_cast<unsigned long long>(injected.error_frames_sent),
      static_cast<unsigned long long>(injected.error_frames_failed),
      static_cast<unsigned long long>(injected.link_changes),
      static_cast<unsigned long long>(injected.flood_frames_sent),
      static_cast<unsigned long long>(injected.flood_frames_refused));
}

// The truth and trace files and the bus: what the emulator needs from the machine before it runs.
struct Outputs {
  FilePtr truth_file;
  FilePtr trace_file;
  std::optional<qrecover::can::SocketCanTransport> transport;
};

bool openOutputs(const qrecover::emu::EmuOptions& options, const std::string& interface,
                 Outputs& outputs) {
  if (!openOutput(options.truth_path, outputs.truth_file) ||
      !openOutput(options.trace_path, outputs.trace_file)) {
    return false;
  }
  outputs.transport = openBus(interface);
  return outputs.transport.has_value();
}

// Builds the vehicle of `scenario` on the opened outputs, runs it and prints the summary.
int emulate(const qrecover::emu::EmuOptions& options, const qrecover::config::Config& config,
            const qrecover::plant::Scenario& scenario, const std::string& interface,
            Outputs& outputs) {
  const std::int64_t start_ns = monotonicNs();
  const RunWindow window = runWindow(options, scenario, start_ns);
  qrecover::plant::ScenarioPlant plant(scenario, start_ns);
  qrecover::emu::VehicleEmulator vehicle(
      plant, {.open_loop = options.open_loop, .hold_until_ns = window.release_ns}, start_ns);
  std::mutex vehicle_mutex;
  qrecover::emu::LockedSpiBus imu_bus(vehicle.imuRegisters(), vehicle_mutex,
                                      [&vehicle] { vehicle.advanceTo(monotonicNs()); });
  std::unique_ptr<qrecover::emu::CuseSpidev> cuse;
  if (options.imu) {
    cuse = serveImu(config, imu_bus);
    if (!cuse) {
      return 1;
    }
  }
  std::optional<qrecover::plant::GroundTruthCsv> truth;
  if (outputs.truth_file) {
    truth.emplace(outputs.truth_file.get());
    truth->writeHeader();
  }
  EscBank bank(*outputs.transport, escConfigs(config, options.resume_after_timeout));
  qrecover::emu::FaultInjector faults(scenario.faults, window.release_ns);
  qrecover::emu::EmuCanFaults can_faults(interface);
  std::optional<qrecover::emu::TraceWriter> trace;
  if (outputs.trace_file) {
    trace.emplace(outputs.trace_file.get());
    bank.setObserver(&*trace);
    traceStart(*trace, bank, start_ns);
  }
  installSignalHandlers();

  CycleLoop loop(
      {*outputs.transport, cuse.get(), vehicle_mutex, vehicle, plant, bank, faults, can_faults,
       truth ? &*truth : nullptr, trace ? &*trace : nullptr, interface, options.log_status},
      window, start_ns);
  const LoopStats stats = loop.run();
  if (cuse) {
    cuse->stop();  // no transfer may run into the plant from here on
  }
  printSummary(bank, outputs.transport->counters(), stats);
  printValidity(stats);
  printImuSummary(vehicle, cuse.get());
  printCanFaults(can_faults);
  return 0;
}

int runEmulator(const qrecover::emu::EmuOptions& options) {
  const std::optional<qrecover::config::Config> config =
      qrecover::config::loadFileOrReport(options.config_path, stderr, "qrecover-emu");
  if (!config) {
    return 1;
  }
  std::optional<qrecover::plant::Scenario> scenario = loadScenarioOrReport(options.scenario_path);
  if (!scenario) {
    return 1;
  }
  applyImuConfig(*config, *scenario);
  const std::string& interface =
      options.interface.empty() ? config->can.interface : options.interface;
  Outputs outputs;
  if (!openOutputs(options, interface, outputs)) {
    return 1;
  }
  return emulate(options, *config, *scenario, interface, outputs);
}

}  // namespace

int main(int argc, char** argv) {
  const qrecover::emu::ParsedOptions parsed =
      qrecover::emu::parseEmuOptions(std::vector<std::string>(argv + 1, argv + argc));
  if (!parsed.options) {
    std::fprintf(stderr, "qrecover-emu: %s\n%s", parsed.error.c_str(),
                 qrecover::emu::emuUsage().c_str());
    return 2;
  }
  if (parsed.options->help) {
    std::fputs(qrecover::emu::emuUsage().c_str(), stdout);
    return 0;
  }
  return runEmulator(*parsed.options);
}
