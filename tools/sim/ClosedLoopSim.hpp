#pragma once
// The whole vehicle in process, deterministic and faster than real time: qrecoverd's loop core
// (with its real IMU stage and ESC link) flying the plant of a scenario through the same
// protocols as on the bench, minus the kernel: the ESC link talks DroneCAN to four emulated AM32
// ESCs over the in-process CAN bus, and the ICM-42688-P driver reads the register model fed by the
// plant's IMU model. Time is a manual clock stepped at the loop's period. What the quantitative
// claims (the paper's experiments, the Monte Carlo envelope) are measured on: the loop core
// itself, never a copy.
//
// One step (period T, time t):
//   1. the plant, its IMU and the register model advance to t under the ESCs' outputs;
//      the ESCs learn the plant's motor speeds, battery voltage and current;
//   2. the ESCs take the frames the loop sent at t - T and send their telemetry;
//   3. the loop core steps at t (reads the IMU's FIFO, the ESC telemetry, commands the ESCs);
//   4. the ESCs' new outputs are what the motors see from t on.
// The loop's cycles are scheduled by the shell's own PeriodScheduler: a fault script's loop_stall
// makes a cycle overrun by its duration, the periods it covers run no cycle and are counted as
// missed, exactly as qrecoverd's real-time shell does (the plant and the ESCs go on meanwhile).
// The script's CAN faults act on the loop's side of the bus (emu::FaultyCanTransport), and its
// setpoint_stop ends the operator's stream: the flight's driver asks setpointsStopped().
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>

#include "can/esc/EscLink.hpp"
#include "can/memory/MemoryCanBus.hpp"
#include "config/Config.hpp"
#include "config/ShippedConfigFile.hpp"
#include "daemon/core/ImuPipeline.hpp"
#include "daemon/core/LoopCore.hpp"
#include "daemon/core/Ports.hpp"
#include "daemon/core/RecoveryGuard.hpp"
#include "daemon/rt/SpscRing.hpp"
#include "realtime/PeriodScheduler.hpp"
#include "tools/emulator/EscBank.hpp"
#include "tools/emulator/FaultInjector.hpp"
#include "tools/emulator/FaultyCanTransport.hpp"
#include "tools/emulator/VehicleEmulator.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/plant/ScenarioPlant.hpp"

namespace qrecover::sim {

/// Every record the loop core publishes goes here (tests keep them; tools summarise them).
using RecordObserver = std::function<void(const daemon::Record&)>;

class ClosedLoopSim final : private emu::FaultHooks {
 public:
  static constexpr std::int64_t kDefaultStartNs = 1'000'000'000;
  /// The loop at config.loop.rate_hz, the plant from `scenario` with the IMU mounted as the
  /// config says; the clock starts at start_ns.
  /// hold_s: a free-mode scenario's vehicle is held still where it starts for this long, then
  /// released with its initial velocity (VehicleEmulatorConfig::hold_until_ns).
  /// config_file: the file `config` came from, whose folder holds a relative guard table.
  ClosedLoopSim(const config::Config& config, const plant::Scenario& scenario,
                RecordObserver observer = {}, double hold_s = 0.0,
                std::int64_t start_ns = kDefaultStartNs,
                const std::filesystem::path& config_file = config::shippedConfigFile());
  ClosedLoopSim(const ClosedLoopSim&) = delete;
  ClosedLoopSim& operator=(const ClosedLoopSim&) = delete;

  /// One loop period.
  void step();
  void steps(std::int64_t count);
  /// Steps until `done()` or `limit_s` of simulated time; whether done() became true.
  bool runUntil(const std::function<bool()>& done, double limit_s);
  /// An operator command into the loop's ring, as qrecoverctl's would arrive.
  bool command(const daemon::Command& command) { return commands_.tryPush(command); }

  [[nodiscard]] std::int64_t nowNs() const noexcept { return clock_.nowNs(); }
  [[nodiscard]] double elapsedS() const noexcept;
  [[nodiscard]] const daemon::LoopCore& core() const noexcept { return core_; }
  [[nodiscard]] const plant::Quadrotor& quadrotor() const noexcept { return vehicle_.quadrotor(); }
  /// The plant itself, for tests that set up a physical situation (e.g. motors already running).
  [[nodiscard]] plant::Quadrotor& quadrotor() noexcept { return plant_.quadrotor(); }
  [[nodiscard]] emu::VehicleEmulator& vehicle() noexcept { return vehicle_; }
  [[nodiscard]] emu::EscBank& escs() noexcept { return escs_; }
  [[nodiscard]] const config::Config& config() const noexcept { return config_; }
  /// The fault script stopped the operator's setpoint stream: send no more setpoints.
  [[nodiscard]] bool setpointsStopped() const noexcept { return setpoints_stopped_; }
  /// The shell's accounting of the loop's periods (late wake-ups, missed periods).
  [[nodiscard]] const daemon::PeriodCounters& periods() const noexcept {
    return scheduler_.counters();
  }

 private:
  class ObserverSink final : public daemon::OutputSink {
   public:
    explicit ObserverSink(RecordObserver observer) : observer_(std::move(observer)) {}
    void publish(const daemon::Record& record) noexcept override {
      if (observer_) {
        observer_(record);
      }
    }

   private:
    RecordObserver observer_;
  };

  /// The config's recovery guard table (daemon::loadStartGuard, as qrecoverd loads it), null when
  /// recovery is off; throws std::runtime_error with the loader's message if the table is
  /// missing, corrupted or computed for other parameters.
  static std::unique_ptr<control::GuardTable> recoveryGuardFor(
      const config::Config& config, const std::filesystem::path& config_file);
  static daemon::LoopCoreConfig withGuard(daemon::LoopCoreConfig core,
                                          const control::ReachabilityGuard* guard);

  /// The config with the scenario's IMU mounting and rate applied to the plant's IMU.
  static plant::Scenario withImuOf(const config::Config& config, plant::Scenario scenario);

  // emu::FaultHooks: the script's faults beyond the vehicle's parts.
  bool canErrorFrames(int count) noexcept override;
  bool canLink(bool up) noexcept override;
  bool canFlood(std::int64_t duration_ns) noexcept override;
  bool stopSetpoints() noexcept override;
  bool stallLoop(std::int64_t duration_ns) noexcept override;

  config::Config config_;
  std::int64_t period_ns_;
  std::int64_t start_ns_;
  daemon::ManualClock clock_;
  can::MemoryCanBus bus_{4};
  can::MemoryCanBus::Port& esc_port_;
  can::MemoryCanBus::Port& loop_port_;
  emu::EscBank escs_;
  plant::ScenarioPlant plant_;
  emu::VehicleEmulator vehicle_;
  emu::FaultInjector faults_;  ///< the scenario's [[faults.event]] script
  emu::FaultyCanTransport loop_transport_;
  can::EscLink link_;
  daemon::ImuPipeline imu_;
  rt::SpscRing<daemon::Command> commands_{64};
  ObserverSink sink_;
  std::unique_ptr<control::GuardTable> guard_;
  daemon::LoopCore core_;
  daemon::PeriodScheduler scheduler_;
  std::int64_t stall_ns_ = 0;  ///< the coming cycle overruns by this much
  bool setpoints_stopped_ = false;
};

}  // namespace qrecover::sim
