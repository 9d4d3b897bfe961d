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
//   5. ESC link       esc.poll(now); staleness, reboots, foreign master (EscMonitor); the
//                     transport's link, error frames and drops (CanMonitor); listen before
//                     talking: while DISARMED nothing goes out until the bus was quiet (no other
//                     master) for the listen window
//   6. vehicle        setpoint stream timeout, operator commands, ESC and IMU failsafe
//   6a. resume        a pending kResumeInFlight: ARMED in RECOVERY once the arm guard passes
//                     (the setpoint timeout running from then); kResumeInFailsafe: FAILSAFE
//   6b. modes         while ARMED, the recovery automaton on the detector's output (FlightModes)
//   7. motors         the controller by mode (below), zero to an ESC that must see one
//   8. RawCommand     exactly one per cycle (none while listening)
//   9. broadcasts     ArmingStatus and NodeStatus, by time (none while listening)
//  10. record         one CycleRecord (the events went out as they happened)
//
// The motors by state and mode:
//   DISARMED, KILLED      zero
//   ARMED, NORMAL         no setpoint stream since arming: every motor at idle (armed on the
//                         ground); a stream: the attitude controller tracks its setpoint, the
//                         collective scaled by the learnt hover ratio (and, after a recovery,
//                         the descent arrest until the fall has stopped)
//   ARMED, COLLISION      every motor at the idle floor, the controller off (never stopped: a
//                         sensorless motor needs 0.1 s to restart)
//   ARMED, IDLING         every motor at the idling throttle
//   ARMED, RECOVERY       the recovery controller drives the attitude level (yaw kept), the
//                         collective cut while the thrust axis points down
//   FAILSAFE              flying (a stream ran): level at the descent thrust, with the attitude
//                         if the IMU is ready, open loop if not; never flying: idle
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "can/esc/EscLink.hpp"
#include "config/Config.hpp"
#include "control/AttitudeThrustController.hpp"
#include "control/FlightModes.hpp"
#include "daemon/core/CanMonitor.hpp"
#include "daemon/core/EscMonitor.hpp"
#include "daemon/core/ExpectedThrust.hpp"
#include "daemon/core/ImuSource.hpp"
#include "daemon/core/PeriodicSchedule.hpp"
#include "daemon/core/Ports.hpp"
#include "daemon/core/SetpointStream.hpp"
#include "daemon/core/StageObserver.hpp"
#include "daemon/core/VehicleStateMachine.hpp"
#include "daemon/rt/SpscRing.hpp"
#include "estimation/HoverThrustEstimator.hpp"
#include "records/Command.hpp"
#include "records/Records.hpp"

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
  /// An ESC whose error count rose blocks arming for this long after the last rise [ns].
  std::int64_t esc_error_holdoff_ns = 1'000'000'000;
  /// Collective thrust of the level-hover setpoint held without a stream [0, 1].
  float hover_collective_thrust = 0.0F;
  /// Cycles of zero command an ESC gets after arming or after it rebooted, before idle [cycles].
  /// Two, so that a zero follows the ArmingStatus 255 sent at the end of the first one.
  std::uint8_t zero_command_cycles = 2;

  /// The loop's period [ns].
  std::int64_t period_ns = 1'000'000;
  /// The controllers (normal and recovery profiles) and the airframe they model.
  control::AttitudeThrustConfig controller = control::defaultAttitudeThrustConfig();
  /// false: the baseline (collision handling off, the normal controller only).
  bool recovery_enabled = true;
  control::FlightModesConfig modes{};
  /// The IDLING -> RECOVERY guard (the recovery capture set's table, loadRecoveryGuard), kept by
  /// pointer; it must outlive the core. Null: control::NoGuard, IDLING ends on its timeout.
  const control::ReachabilityGuard* guard = nullptr;
  /// RawCommand of every motor in IDLING [0, 8191].
  std::int16_t idling_command = 0;
  /// The collective that holds the configured vehicle up, m g [N]; the learnt ratio
  /// (hover_thrust) multiplies it and every collective NORMAL, RECOVERY and FAILSAFE fly.
  double hover_thrust_n = 0.536 * 9.80665;
  /// The hover-thrust estimator (its nominal_hover_n is hover_thrust_n).
  estimation::HoverThrustEstimatorParams hover_thrust{};
  /// RECOVERY's collective: hover + m descent_gain v_down [1/s], so that the fall the tumble gave
  /// the vehicle is stopped (v_down integrated from the world acceleration since the collision).
  double descent_gain_1_s = 8.0;
  /// FAILSAFE in the air: this fraction of the hover thrust, a slow descent [0, 1].
  double failsafe_descent_fraction = 0.9;
  /// Listen before talking: a DISARMED core sends nothing (no RawCommand, ArmingStatus or
  /// NodeStatus) until it has heard the bus for this long without another master's RawCommand or
  /// ArmingStatus, counted from its start or from the latest one; arming waits for it too [ns].
  /// Longer than a period of the slowest such broadcast (ArmingStatus, at 1 Hz or faster); 0: off.
  std::int64_t listen_ns = 1'100'000'000;
  /// The same while a kResumeInFlight waits: in the air every moment counts, and a master that
  /// keeps the ESCs spinning must command them within their 250 ms timeout (AM32) [ns]; 0: off.
  std::int64_t resume_listen_ns = 300'000'000;
  /// How long a kResumeInFlight waits for the IMU and the ESCs before it is refused [ns]: a
  /// takeover later than this would catch a vehicle that has fallen too far to be worth it.
  std::int64_t resume_window_ns = 1'000'000'000;
  ExpectedThrust::Params motors{};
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

  /// Told the end of every stage of step() (StageObserver.hpp); null (the default): nobody. The
  /// observer must outlive the core or be reset first. The IMU source has its own (ImuPipeline).
  void setStageObserver(StageObserver* observer) noexcept { observer_ = observer; }

  [[nodiscard]] VehicleState state() const noexcept { return vehicle_.state(); }
  [[nodiscard]] const Setpoint& setpoint() const noexcept { return setpoint_stream_.current(); }
  [[nodiscard]] const std::array<std::int16_t, can::kMotorCount>& lastCommand() const noexcept {
    return motor_command_;
  }
  [[nodiscard]] std::uint64_t cycles() const noexcept { return cycle_; }
  /// Cycles that sent nothing, listening for another master before talking.
  [[nodiscard]] std::uint64_t silentCycles() const noexcept { return silent_cycles_; }
  /// From the last cycle's start to its RawCommand's send [ns] (its IMU read and control come
  /// first).
  [[nodiscard]] std::int64_t lastSendOffsetNs() const noexcept { return last_send_offset_ns_; }
  [[nodiscard]] const ImuView& imu() const noexcept { return imu_.view(); }
  [[nodiscard]] control::FlightMode mode() const noexcept { return modes_.mode(); }
  [[nodiscard]] const control::ControlOutput& lastControl() const noexcept { return control_; }
  [[nodiscard]] const estimation::HoverThrustEstimator& hoverThrust() const noexcept {
    return hover_thrust_;
  }

 private:
  void reportShell(std::int64_t now_ns) noexcept;
  void readImu(std::int64_t now_ns) noexcept;
  void drainCommands() noexcept;
  void observeEscs(std::int64_t now_ns) noexcept;
  /// Listen before talking: whether the bus has been quiet for the window (listening_).
  void listenToTheBus(std::int64_t now_ns) noexcept;
  /// Whether this cycle's frames go out (talking_), once the vehicle's state is known.
  void gateSends() noexcept;
  void runVehicle(std::int64_t now_ns) noexcept;
  void runResume(std::int64_t now_ns) noexcept;
  void publishResumeRefused(const Command& resume, Reason reason, std::int64_t now_ns) noexcept;
  void runFlightModes(std::int64_t now_ns) noexcept;
  void publishModeChange(const control::ModeTransition& t, std::int64_t now_ns) noexcept;
  /// The vertical speed from the world acceleration (eq. 11), down positive, into descent_m_s_.
  void integrateDescent() noexcept;
  /// NORMAL's descent arrest after a recovery: how long it has run, and whether it is done.
  void followDescentArrest() noexcept;
  /// The collective's factor that stops the fall: 1 + descent_gain v_down / g, in [0, 3].
  [[nodiscard]] double descentArrestFactor() const noexcept;
  /// The hover-thrust estimator on this cycle's sample and the thrust of the period it measured,
  /// where the thrust axis reads the rotors alone (learnsHoverThrust).
  void learnHoverThrust() noexcept;
  [[nodiscard]] bool learnsHoverThrust() const noexcept;
  /// The vertical speed since the vehicle was last far from its setpoint (learnsHoverThrust).
  void followManoeuvre() noexcept;
  void computeMotorCommands(std::int64_t now_ns) noexcept;
  void runController(const Eigen::Quaterniond& q_setpoint, double collective_n,
                     control::ControlProfile profile, std::int64_t now_ns,
                     bool integral_may_learn = true) noexcept;
  void allMotors(std::int16_t command) noexcept;
  void leverOffTheWall() noexcept;
  /// The mean voltage the fresh ESCs report [V], 0 if none (the motor model then uses nominal).
  [[nodiscard]] double readBatteryVoltageV() const noexcept;
  void sendRawCommand() noexcept;
  void sendBroadcasts(std::int64_t now_ns) noexcept;
  void publishCycle(std::int64_t now_ns) noexcept;
  /// What the cycle read (raw IMU samples, commands, ESC reports): qrecover-replay's inputs.
  void recordInputs(CycleRecord& record) const noexcept;

  void sendArmingStatus() noexcept;
  [[nodiscard]] VehicleInputs vehicleInputs() const noexcept;

  LoopCoreConfig config_;
  const Clock& clock_;
  ImuSource& imu_;
  can::EscLink& esc_;
  rt::SpscRing<Command>& commands_;
  EventNumberingSink sink_;  // in front of the sink given: every event numbered
  StageObserver* observer_ = nullptr;

  VehicleStateMachine vehicle_;
  EscMonitor esc_monitor_;
  CanMonitor can_monitor_;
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

  control::AttitudeThrustController controller_;
  control::NoGuard no_guard_{};
  control::FlightModes modes_;
  ExpectedThrust expected_thrust_;
  estimation::HoverThrustEstimator hover_thrust_;
  struct Manoeuvre {
    bool active = false;          // far from the setpoint since, and not slow again yet
    double speed_down_m_s = 0.0;  // the world acceleration integrated since [m/s]
    double elapsed_s = 0.0;
  };
  Manoeuvre manoeuvre_{};
  Eigen::Quaterniond recovery_setpoint_ = Eigen::Quaterniond::Identity();
  control::ControlOutput control_{};
  bool controlling_ = false;  // the controller produced this cycle's commands
  bool flying_ = false;       // a setpoint stream has run since arming, or resumed in flight
  // A resume command waiting for the arm guard until resume_deadline_ns_ (runResume).
  std::optional<Command> resume_pending_;
  std::int64_t resume_deadline_ns_ = 0;
  std::int64_t last_control_ns_ = 0;
  std::uint64_t collisions_reported_ = 0;
  /// Vertical speed since the last collision, down positive [m/s]: the world acceleration
  /// (eq. 11) integrated from the impact until the descent arrest is done, where level flight
  /// had none.
  double descent_m_s_ = 0.0;
  /// NORMAL after a recovery, still stopping the fall: time since it started [s]; < 0: not.
  double descent_arrest_s_ = -1.0;
  double descent_settled_s_ = 0.0;  // the integrated speed within kDescentSettledM_s for this long
  double battery_voltage_v_ = 0.0;  // this cycle's readBatteryVoltageV()

  // Listen before talking (gateSends): the bus not yet heard quiet for the window; this cycle's
  // frames go out.
  bool listening_ = false;
  bool talking_ = false;
  std::uint64_t silent_cycles_ = 0;

  ImuStatus imu_status_before_ = ImuStatus::kStarting;
  bool imu_lost_ = false;  // this cycle's update took the IMU from kReady to not ready

  std::uint64_t cycle_ = 0;
  std::int64_t cycle_start_ns_ = 0;
  std::int64_t last_send_offset_ns_ = 0;
  std::uint64_t late_wakeups_ = 0;
  std::uint64_t missed_periods_ = 0;
  std::uint64_t missed_periods_reported_ = 0;
  std::int64_t overrun_reported_ns_ = 0;
  static constexpr std::int64_t kOverrunReportPeriodNs = 1'000'000'000;
};

}  // namespace qrecover::daemon
