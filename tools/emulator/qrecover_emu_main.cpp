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

#include <array>
#include <cerrno>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <mutex>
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

}  // namespace

int main(int argc, char** argv) {
  const qrecover::emu::ParsedOptions parsed =
      qrecover::emu::parseEmuOptions(std::vector<std::string>(argv + 1, argv + argc));
  if (!parsed.options) {
    std::fprintf(stderr, "qrecover-emu: %s\n%s", parsed.error.c_str(),
                 qrecover::emu::emuUsage().c_str());
    return 2;
  }
  const qrecover::emu::EmuOptions& options = *parsed.options;
  if (options.help) {
    std::fputs(qrecover::emu::emuUsage().c_str(), stdout);
    return 0;
  }

  const std::optional<qrecover::config::Config> loaded =
      qrecover::config::loadFileOrReport(options.config_path, stderr, "qrecover-emu");
  if (!loaded) {
    return 1;
  }
  const qrecover::config::Config& config = *loaded;
  const std::string interface =
      options.interface.empty() ? config.can.interface : options.interface;

  qrecover::plant::Scenario scenario;
  try {
    scenario = options.scenario_path.empty() ? restScenario()
                                             : qrecover::plant::loadScenario(options.scenario_path);
  } catch (const qrecover::plant::ScenarioError& e) {
    for (const std::string& message : e.messages()) {
      std::fprintf(stderr, "qrecover-emu: %s\n", message.c_str());
    }
    return 1;
  }
  applyImuConfig(config, scenario);

  std::unique_ptr<std::FILE, FileCloser> truth_file;
  if (!options.truth_path.empty()) {
    truth_file.reset(std::fopen(options.truth_path.c_str(), "w"));
    if (!truth_file) {
      std::fprintf(stderr, "qrecover-emu: cannot write %s\n", options.truth_path.c_str());
      return 1;
    }
  }

  std::unique_ptr<std::FILE, FileCloser> trace_file;
  if (!options.trace_path.empty()) {
    trace_file.reset(std::fopen(options.trace_path.c_str(), "w"));
    if (!trace_file) {
      std::fprintf(stderr, "qrecover-emu: cannot write %s\n", options.trace_path.c_str());
      return 1;
    }
  }

  std::string error;
  std::optional<qrecover::can::SocketCanTransport> transport =
      qrecover::can::SocketCanTransport::open(interface, {}, &error);
  if (!transport) {
    std::fprintf(stderr, "qrecover-emu: %s\n", error.c_str());
    return 1;
  }
  // An AM32 ESC takes nothing else; the filter spares the loop everyone else's traffic.
  const std::array<std::uint16_t, 2> wanted{qrecover::dronecan::RawCommand::kDataTypeId,
                                            qrecover::dronecan::ArmingStatus::kDataTypeId};
  if (!transport->setDataTypeFilter(wanted)) {
    std::fprintf(stderr, "qrecover-emu: cannot set the receive filter on %s\n", interface.c_str());
    return 1;
  }

  const std::int64_t start_ns = monotonicNs();
  qrecover::plant::ScenarioPlant plant(scenario, start_ns);
  const auto hold_ns = static_cast<std::int64_t>(options.hold_s * static_cast<double>(kNsPerS));
  qrecover::emu::VehicleEmulator vehicle(
      plant, {.open_loop = options.open_loop, .hold_until_ns = start_ns + hold_ns}, start_ns);
  std::mutex vehicle_mutex;
  qrecover::emu::LockedSpiBus imu_bus(vehicle.imuRegisters(), vehicle_mutex,
                                      [&vehicle] { vehicle.advanceTo(monotonicNs()); });
  std::unique_ptr<qrecover::emu::CuseSpidev> cuse;
  if (options.imu) {
    const std::optional<std::string> name = cuseNameOf(config.imu.spi_device);
    if (!name) {
      std::fprintf(stderr,
                   "qrecover-emu: imu.spi_device = %s: the emulated device must sit directly "
                   "under /dev (CUSE creates /dev/<name>)\n",
                   config.imu.spi_device.c_str());
      return 1;
    }
    cuse = qrecover::emu::CuseSpidev::start(*name, imu_bus, &error);
    if (!cuse) {
      std::fprintf(stderr, "qrecover-emu: cannot serve the IMU: %s\n", error.c_str());
      return 1;
    }
    // On the daemon's loop CPU a transfer is a local hand-over (the loop sleeps in the ioctl
    // while the server runs); across CPUs each of its three FUSE round trips waits for the other
    // CPU to wake, which under QEMU's software emulation costs milliseconds.
    if (config.loop.cpu >= 0 && !cuse->pinServerThread(config.loop.cpu, &error)) {
      std::fprintf(stderr, "qrecover-emu: warning: %s\n", error.c_str());
    }
  }
  std::optional<qrecover::plant::GroundTruthCsv> truth;
  if (truth_file) {
    truth.emplace(truth_file.get());
    truth->writeHeader();
  }

  EscBank bank(*transport, escConfigs(config, options.resume_after_timeout));
  qrecover::emu::FaultInjector faults(scenario.faults, start_ns + hold_ns);
  qrecover::emu::EmuCanFaults can_faults(interface);
  std::optional<qrecover::emu::TraceWriter> trace;
  if (trace_file) {
    trace.emplace(trace_file.get());
    bank.setObserver(&*trace);
  }
  installSignalHandlers();

  // --duration, else the scenario's run time, else until a signal.
  const double duration_s = options.duration_s > 0.0         ? options.duration_s
                            : !options.scenario_path.empty() ? scenario.duration_s
                                                             : 0.0;
  const auto duration_ns = static_cast<std::int64_t>(duration_s * static_cast<double>(kNsPerS));
  std::int64_t release_ns = start_ns + hold_ns;
  std::int64_t stop_ns = duration_s > 0.0 ? release_ns + duration_ns : INT64_MAX;
  if (trace) {
    for (std::size_t i = 0; i < EscBank::kEscCount; ++i) {
      trace->write(bank.esc(i), start_ns, 0, "start");
    }
    trace->flush();
  }

  LoopStats loop;
  bool ready = false;
  std::int64_t deadline_ns = start_ns;
  std::int64_t next_log_ns = start_ns + kNsPerS;
  while (g_stop == 0) {
    const std::int64_t now_ns = monotonicNs();
    if (now_ns >= stop_ns) {
      break;
    }
    // Ready once the bus is up and the IMU's device node exists (udev/devtmpfs create it a moment
    // after CUSE's init reply; a daemon started on "ready" must find it).
    if (!ready && transport->linkUp() && (!cuse || access(cuse->devicePath().c_str(), F_OK) == 0)) {
      if (cuse) {
        std::printf("qrecover-emu: imu on %s\n", cuse->devicePath().c_str());
      }
      std::printf("qrecover-emu: ready on %s\n", interface.c_str());
      std::fflush(stdout);
      ready = true;
      if (hold_ns > 0) {
        // The hold counts from here: a loaded machine may take long to create the IMU's node,
        // and the daemon can only start now.
        release_ns = now_ns + hold_ns;
        stop_ns = duration_s > 0.0 ? release_ns + duration_ns : INT64_MAX;
        faults.setRelease(release_ns);
        const std::lock_guard lock(vehicle_mutex);
        vehicle.holdUntil(release_ns);
      }
    }
    {
      // The plant up to now under the ESCs' last outputs; the ESCs then report its motors.
      const std::lock_guard lock(vehicle_mutex);
      vehicle.advanceTo(now_ns);
      const std::size_t skipped_before = faults.skipped();
      if (faults.apply(now_ns, bank, vehicle.imuRegisters(), plant.quadrotor(), &can_faults) > 0) {
        std::printf(
            "qrecover-emu: fault %zu of %zu %s\n", faults.applied(), faults.total(),
            faults.skipped() > skipped_before ? "not played here (the daemon's side)" : "injected");
        std::fflush(stdout);
      }
      vehicle.reportRotorsTo(bank);
      if (truth) {
        truth->writeIfDue(now_ns, vehicle.quadrotor());
      }
    }
    bank.step(now_ns);
    {
      const std::lock_guard lock(vehicle_mutex);
      vehicle.takeEscOutputs(bank);
    }
    ++loop.cycles;
    if (trace) {
      trace->flush();
    }
    if (options.log_status && now_ns >= next_log_ns) {
      next_log_ns += kNsPerS;
      for (std::size_t i = 0; i < EscBank::kEscCount; ++i) {
        printState(bank.esc(i));
      }
      std::fflush(stdout);
    }

    deadline_ns += kPeriodNs;
    sleepUntil(deadline_ns);
    const std::int64_t lateness_ns = monotonicNs() - deadline_ns;
    loop.max_lateness_ns = std::max(loop.max_lateness_ns, lateness_ns);
    if (deadline_ns >= release_ns) {
      loop.max_lateness_in_flight_ns = std::max(loop.max_lateness_in_flight_ns, lateness_ns);
    }
    if (lateness_ns >= kPeriodNs) {
      ++loop.late_cycles;
    }
    if (lateness_ns >= kResyncAfterNs) {
      ++loop.resyncs;
      deadline_ns = monotonicNs();
    }
  }

  if (cuse) {
    cuse->stop();  // no transfer may run into the plant from here on
  }
  printSummary(bank, transport->counters(), loop);
  // The plant itself always advances to the true time (and to every SPI transfer's), but an
  // emulator that fell behind picked up the ESC commands late and sent their telemetry late: the
  // run's figures would not be the vehicle's. A test retries such a run.
  constexpr std::int64_t kValidLatenessNs = 20'000'000;
  if (loop.max_lateness_in_flight_ns > kValidLatenessNs) {
    std::printf("qrecover-emu: run invalid: fell behind by %.1f ms after the release\n",
                static_cast<double>(loop.max_lateness_in_flight_ns) / 1e6);
  } else {
    std::printf("qrecover-emu: run valid: at most %.1f ms behind after the release\n",
                static_cast<double>(loop.max_lateness_in_flight_ns) / 1e6);
  }
  printImuSummary(vehicle, cuse.get());
  const qrecover::emu::EmuCanFaultCounters injected = can_faults.counters();
  std::printf(
      "qrecover-emu: can faults: error frames sent %llu (failed %llu), link changes %llu, flood "
      "frames sent %llu (refused, queue full: %llu)\n",
      static_cast<unsigned long long>(injected.error_frames_sent),
      static_cast<unsigned long long>(injected.error_frames_failed),
      static_cast<unsigned long long>(injected.link_changes),
      static_cast<unsigned long long>(injected.flood_frames_sent),
      static_cast<unsigned long long>(injected.flood_frames_refused));
  return 0;
}
