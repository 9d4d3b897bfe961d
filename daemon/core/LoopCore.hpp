#pragma once
// The loop core of qrecoverd: one step() per cycle, a short sequence of named stages over small
// interfaces (Clock, the command ring, the ESC link, OutputSink) and nothing else, so that the
// same code runs in the SCHED_FIFO shell, in deterministic tests and in the Monte Carlo tool.
// No I/O of its own: step() allocates nothing, takes no lock and makes no system call beyond what
// the interfaces do (the shell's clock is vDSO, its sink a lock-free ring, the link's transport
// one CAN write per frame).
//
// A cycle (step):
//   1. clock          read the time once; every stage uses it
//   2. shell report   missed periods the shell counted since the last cycle -> kOverrun
//   3. IMU            every sample since the last cycle through the estimator (ImuSource)
//   4. commands       take up to kMaxCommandsPerCycle from the ring
//   5. ESC link       esc.poll(now); staleness, reboots, foreign master (EscMonitor)
//   6. vehicle        setpoint stream timeout, operator commands, ESC and IMU failsafe
//      (the collision detector and the controller join here, as stages of their own)
//   7. motors         idle while ARMED/FAILSAFE, zero otherwise, zero to an ESC that must see one
//   8. RawCommand     exactly one per cycle
//   9. broadcasts     ArmingStatus and NodeStatus, by time
//  10. record         one CycleRecord (the events went out as they happened)
#include <array>
#include <cstddef>
#include <cstdint>

#include "can/esc/EscLink.hpp"
#include "config/Config.hpp"
#include "daemon/core/Command.hpp"
#include "daemon/core/EscMonitor.hpp"
#include "daemon/core/ImuSource.hpp"
#include "daemon/core/PeriodicSchedule.hpp"
#include "daemon/core/Ports.hpp"
#include "daemon/core/Records.hpp"
#include "daemon/core/SetpointStream.hpp"
#include "daemon/core/VehicleStateMachine.hpp"
#include "daemon/rt/SpscRing.hpp"

namespace qrecover::daemon {

struct LoopCoreConfig {
  /// RawCommand to every motor while ARMED or FAILSAFE [int14 raw, 0..8191].
  std::int16_t idle_command = 0;
  /// Between two ArmingStatus broadcasts [ns] (ArduPilot: 2 Hz).
  std::int64_t arming_status_period_ns = 500'000'000;
  /// Between two NodeStatus heartbeats [ns] (DroneCAN: at least 1 Hz; offline after 3 s).
  std::int64_t node_status_period_ns = 1'000'000'000;
  /// A started setpoint stream without a sample for longer than this has stopped [ns].
  std::int64_t setpoint_timeout_ns = 200'000'000;
  /// Arming is refused for this long after a foreign RawCommand was heard [ns].
  std::int64_t foreign_master_holdoff_ns = 500'000'000;
  /// Collective thrust of the level-hover setpoint held without a stream [0, 1].
  float hover_collective_thrust = 0.0F;
  /// Cycles of zero command an ESC gets after arming or after it rebooted, before idle [cycles].
  /// Two, so that a zero follows the ArmingStatus 255 sent at the end of the first one.
  std::uint8_t zero_command_cycles = 2;
};

/// The loop core's settings from a validated configuration.
LoopCoreConfig loopCoreConfigFrom(const config::Config& config) noexcept;

class LoopCore {
 public:
  /// Commands beyond this many per cycle wait in the ring for the next: the work of a cycle is
  /// bounded whatever the command socket does.
  static constexpr std::size_t kMaxCommandsPerCycle = 16;

  /// The core keeps references to everything; they must outlive it. Uptime counts from here.
  LoopCore(const LoopCoreConfig& config, const Clock& clock, ImuSource& imu, can::EscLink& esc,
           rt::SpscRing<Command>& commands, OutputSink& sink) noexcept;

  LoopCore(const LoopCore&) = delete;
  LoopCore& operator=(const LoopCore&) = delete;

  /// One cycle (see the stages above).
  void step() noexcept;

  /// For SIGTERM/SIGINT, on the loop's thread after its last step(): DISARMED (event reason
  /// kShutdown), then a zero RawCommand, then ArmingStatus DISARMED. Arming is refused from then
  /// on; step() may still be called and sends zeros.
  void shutdown() noexcept;

  /// The shell's cumulative counts of late wakeups and missed periods, carried by the next
  /// CycleRecords; an increase of missed periods gives one kOverrun event.
  void setShellCounters(std::uint64_t late_wakeups, std::uint64_t missed_periods) noexcept {
    late_wakeups_ = late_wakeups;
    missed_periods_ = missed_periods;
  }

  [[nodiscard]] VehicleState state() const noexcept { return vehicle_.state(); }
  [[nodiscard]] const Setpoint& setpoint() const noexcept { return setpoint_stream_.current(); }
  [[nodiscard]] const std::array<std::int16_t, can::kMotorCount>& lastCommand() const noexcept {
    return motor_command_;
  }
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycle_; }
  [[nodiscard]] const ImuView& imu() const noexcept { return imu_.view(); }

 private:
  void reportShell(std::int64_t now_ns) noexcept;
  void readImu(std::int64_t now_ns) noexcept;
  void drainCommands() noexcept;
  void observeEscs(std::int64_t now_ns) noexcept;
  void runVehicle(std::int64_t now_ns) noexcept;
  void computeMotorCommands() noexcept;
  void sendRawCommand() noexcept;
  void sendBroadcasts(std::int64_t now_ns) noexcept;
  void publishCycle(std::int64_t now_ns) noexcept;

  void sendArmingStatus() noexcept;
  [[nodiscard]] VehicleInputs vehicleInputs() const noexcept;

  LoopCoreConfig config_;
  const Clock& clock_;
  ImuSource& imu_;
  can::EscLink& esc_;
  rt::SpscRing<Command>& commands_;
  OutputSink& sink_;

  VehicleStateMachine vehicle_;
  EscMonitor esc_monitor_;
  SetpointStream setpoint_stream_;
  PeriodicSchedule arming_schedule_;
  PeriodicSchedule node_status_schedule_;
  std::int64_t start_ns_;

  std::array<Command, kMaxCommandsPerCycle> pending_{};
  std::size_t pending_count_ = 0;
  EntryActions entry_actions_{};

  /// Zero-command cycles still owed to each motor before it may spin.
  std::array<std::uint8_t, can::kMotorCount> zero_cycles_owed_{};
  std::array<std::int16_t, can::kMotorCount> motor_command_{};

  ImuStatus imu_status_before_ = ImuStatus::kStarting;
  bool imu_lost_ = false;  // this cycle's update took the IMU from kReady to not ready

  std::uint64_t cycle_ = 0;
  std::uint64_t late_wakeups_ = 0;
  std::uint64_t missed_periods_ = 0;
  std::uint64_t missed_periods_reported_ = 0;
  std::int64_t overrun_reported_ns_ = 0;
  static constexpr std::int64_t kOverrunReportPeriodNs = 1'000'000'000;
};

}  // namespace qrecover::daemon
