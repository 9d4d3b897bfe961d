#pragma once
// What leaves the loop: one CycleRecord per cycle and an EventRecord per
// event, pushed into the SPSC ring that the normal-priority telemetry thread
// drains (journal, command-socket replies and status, later DDS).
// Trivially copyable and fixed-size: the ring copies them without allocation.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <type_traits>

#include "control/FlightModeTypes.hpp"
#include "records/Command.hpp"

namespace qrecover::daemon {

enum class VehicleState : std::uint8_t {
  kDisarmed,
  kArmed,
  kFailsafe,  ///< armed, but a required input was lost (setpoint stream, ESC)
  kKilled,    ///< motors stopped by `kill`; arming refused until `disarm`
};

enum class EventKind : std::uint8_t {
  kStateChanged,           ///< from -> to, with the cause
  kCommandAccepted,        ///< request_id accepted
  kCommandRefused,         ///< request_id refused, reason says why
  kEscStale,               ///< motor's esc.Status stopped arriving
  kEscFresh,               ///< motor's esc.Status arrives again
  kEscRebooted,            ///< motor's NodeStatus uptime went backwards
  kSetpointTimeout,        ///< the setpoint stream stopped
  kForeignMaster,          ///< another node sends RawCommand on our bus (once per episode)
  kOverrun,                ///< the shell reported missed periods; value = how many more
  kSetpointStreamStarted,  ///< the first sample of a setpoint stream arrived
  kImuStatusChanged,       ///< value = the new ImuStatus
  kImuFault,               ///< reason = which fault, value = how many since the last report
  kModeChanged,            ///< mode_from -> mode_to with mode_cause (the recovery automaton)
  kCollision,              ///< the detector fired: peak and delta_v so far, value = event count
  kEscErrors,    ///< motor's esc.Status error_count rose; value = its count (at most one a second)
  kCanLinkDown,  ///< the CAN interface went down or away; value = losses so far
  kCanLinkUp,    ///< ... and the transport reopened it; value = reopens so far
  kCanErrorFrames,  ///< error frames on the bus; value = how many since the last report (1/s)
  kCanTxDropped,    ///< frames dropped on a full transmit queue; value = since the last (1/s)
};

/// Where the IMU path stands (daemon/core/ImuPipeline).
enum class ImuStatus : std::uint8_t {
  kStarting,     ///< the driver resets, identifies and configures the sensor
  kCalibrating,  ///< samples arrive; the gyro bias is being measured at rest
  kReady,        ///< the attitude estimate is valid: arming allowed
  kLost,         ///< was delivering, now resetting the sensor after a fault
};

enum class Reason : std::uint8_t {
  kNone,
  kOperator,  ///< asked for by qrecoverctl
  kEscStale,  ///< an ESC reports no status
  kKilled,    ///< kill is latched: disarm first
  kAlreadyArmed,
  kNotArmed,
  kImuNotReady,
  kConfigInvalid,
  kForeignMaster,  ///< another node commands the ESCs
  kSetpointTimeout,
  kShutdown,         ///< SIGTERM/SIGINT
  kInvalidSetpoint,  ///< setpoint not finite, not a unit quaternion, or thrust not in [0, 1]
  kImuLost,          ///< the IMU stopped delivering samples
  // IMU faults (kImuFault events), one per counter of the driver:
  kImuTransferError,   ///< an SPI transfer failed (spidev ioctl error)
  kImuWrongWhoAmI,     ///< WHO_AM_I is not 0x47
  kImuConfigMismatch,  ///< a configuration register read back wrong
  kImuFifoOverflow,    ///< the FIFO overflowed: samples were lost
  kImuBadData,         ///< a FIFO header or sample was invalid
  kImuFrozen,          ///< the sensor repeated the same raw values: stuck
  kImuClipping,        ///< samples at the end of the gyro or accelerometer range
  kImuReset,           ///< the driver reset the sensor
  kEscErrors,          ///< an ESC reported new errors within the hold-off (esc.Status error_count)
  kResumedInFlight,    ///< a restarted daemon took over a vehicle its predecessor flew
  kCanLinkDown,        ///< the CAN interface is down (ENETDOWN) or gone
  kCanBusErrors,       ///< error frames: bus errors, controller warnings
  kCanBusOff,          ///< error frames including a bus-off: the controller left the bus
  kCanQueueFull,       ///< the transmit queue was full (ENOBUFS): a saturated bus
  kBusListening,       ///< not yet heard the ESC bus quiet for the listen window: silent
};

/// One FIFO sample as the ICM-42688-P driver read it: what qrecover-replay feeds the IMU stage
/// again (spi::icm42688SampleFromRaw rebuilds the driver's sample bit for bit).
struct RawImuSample {
  std::int32_t time_offset_ns = 0;      ///< its time minus the cycle's time_ns [ns], <= 0
  std::array<std::int16_t, 3> accel{};  ///< FIFO counts, sensor axes (2048 LSB/g)
  std::array<std::int16_t, 3> gyro{};   ///< FIFO counts, sensor axes (16.4 LSB/(deg/s))
};

/// What the ESC link knew of one ESC at the end of the cycle's poll: with CycleRecord::esc_rpm,
/// everything the loop core reads of it (qrecover-replay sends it again as esc.Status frames).
struct EscFeedback {
  /// The latest esc.Status's receive time minus the cycle's time_ns [ns]: <= 0, clamped at
  /// kStatusTooOld; kStatusNever: none received yet.
  std::int32_t status_offset_ns = kStatusNever;
  float voltage_v = 0.0F;         ///< [V] as decoded (float16)
  std::uint32_t error_count = 0;  ///< esc.Status error_count
  std::uint32_t reboots = 0;      ///< NodeStatus uptime went backwards, cumulative
  static constexpr std::int32_t kStatusNever = std::numeric_limits<std::int32_t>::min();
  static constexpr std::int32_t kStatusTooOld = kStatusNever + 1;
};

/// Samples and commands a CycleRecord carries per cycle; more than these are counted
/// (imu_samples, commands_taken) but not kept, and such a cycle cannot be replayed exactly.
inline constexpr std::size_t kRecordedImuSamples = 16;  // 8 kHz ODR, or a 14 ms stall at 1 kHz
inline constexpr std::size_t kRecordedCommands = 4;

struct CycleRecord {
  std::int64_t time_ns = 0;  ///< CLOCK_MONOTONIC at the cycle's start
  std::uint64_t cycle = 0;
  VehicleState state = VehicleState::kDisarmed;
  std::uint8_t esc_stale_mask = 0;        ///< bit i: motor i+1 stale
  std::uint8_t esc_error_mask = 0;        ///< bit i: motor i+1 reported new errors recently
  bool setpoint_from_stream = false;      ///< false: holding level hover (no stream running)
  bool bus_listening = false;             ///< sent nothing: listening for another master
  std::array<std::int16_t, 4> command{};  ///< RawCommand sent, per motor
  std::array<std::int32_t, 4> esc_rpm{};  ///< last reported, per motor
  /// The setpoint in force: unit quaternion (w, x, y, z), world from body.
  std::array<float, 4> setpoint_attitude_wxyz{1.0F, 0.0F, 0.0F, 0.0F};
  /// Collective thrust as a fraction of the four motors' maximum [0, 1].
  float setpoint_collective_thrust = 0.0F;
  std::uint64_t late_wakeups = 0;  ///< the shell's counters, cumulative
  std::uint64_t missed_periods = 0;
  std::uint64_t can_tx_dropped = 0;  ///< CAN frames the transport dropped, cumulative

  // The IMU and the attitude estimate (daemon/core/ImuPipeline).
  ImuStatus imu_status = ImuStatus::kStarting;
  std::uint8_t imu_samples = 0;          ///< samples read this cycle
  std::int64_t imu_sample_time_ns = 0;   ///< the newest sample's time, 0 before the first
  std::uint64_t imu_samples_total = 0;   ///< cumulative
  std::uint32_t imu_fifo_overflows = 0;  ///< cumulative
  std::uint64_t imu_samples_lost = 0;    ///< flushed with an overflowed FIFO, cumulative
  std::uint32_t imu_errors = 0;          ///< every other counted IMU fault, cumulative
  /// Estimated attitude, unit quaternion (w, x, y, z), world (NED) from body (FRD).
  std::array<float, 4> attitude_wxyz{1.0F, 0.0F, 0.0F, 0.0F};
  std::array<float, 3> rate_rad_s{};        ///< bias-corrected body rates
  std::array<float, 3> accel_world_m_s2{};  ///< eq. 11: the vehicle's acceleration, NED
  std::array<float, 3> gyro_bias_rad_s{};   ///< the estimate in use

  // Collision recovery (control/FlightModes, estimation/CollisionDetector, control/).
  control::FlightMode mode = control::FlightMode::kNormal;
  bool collision_active = false;          ///< the detector's event is open
  bool collision_strong = false;          ///< its strength says IDLING
  float horizontal_residual_m_s2 = 0.0F;  ///< eq. 12's quantity, thrust removed
  float collision_peak_m_s2 = 0.0F;       ///< the open (or last) impact
  float collision_delta_v_m_s = 0.0F;
  float guard_value = 0.0F;  ///< the IDLING -> RECOVERY guard's value (<= 0: inside), 0 elsewhere
  std::array<float, 3> rate_setpoint_rad_s{};  ///< omega_des (eq. 15), 0 when not controlling
  std::array<float, 3> torque_setpoint_n_m{};  ///< tau_des (eq. 17)
  float collective_setpoint_n = 0.0F;          ///< after the RECOVERY cut
  bool allocation_saturated = false;           ///< roll/pitch torque did not fit
  float battery_voltage_v = 0.0F;              ///< from the ESCs, 0 if none reported
  float hover_thrust_ratio = 0.0F;             ///< learnt hover thrust / (config mass x g)
  std::array<float, 3> rate_integral_n_m{};    ///< the rate integral tau_i (eq. 17)

  // The loop's inputs, for qrecover-replay: the raw IMU samples, the commands and what the ESCs
  // reported (everything else the core reads is above: the shell's counters).
  bool imu_driver_running = false;  ///< the driver was reading the FIFO (not resetting)
  std::array<RawImuSample, kRecordedImuSamples> imu_raw{};  ///< the first min(imu_samples, 16)
  std::uint8_t commands_taken = 0;  ///< from the command ring this cycle (up to 16)
  std::array<Command, kRecordedCommands> commands{};  ///< the first min(commands_taken, 4)
  std::array<EscFeedback, 4> esc{};                   ///< per motor
  std::uint32_t foreign_raw_commands = 0;  ///< RawCommand, ArmingStatus heard from another master
  /// The latest one's receive time minus time_ns [ns], clamped as EscFeedback's; kStatusNever.
  std::int32_t foreign_raw_command_offset_ns = EscFeedback::kStatusNever;
};

struct EventRecord {
  std::int64_t time_ns = 0;
  EventKind kind = EventKind::kStateChanged;
  Reason reason = Reason::kNone;
  VehicleState from = VehicleState::kDisarmed;
  VehicleState to = VehicleState::kDisarmed;
  std::uint8_t motor = 0;  ///< 1..4 for ESC events, 0 otherwise
  std::uint32_t request_id = 0;
  /// Event-specific: missed periods (kOverrun), the stale mask (arm refused for kEscStale),
  /// the ESC's reboot count (kEscRebooted), its error count (kEscErrors).
  std::uint64_t value = 0;
  /// kModeChanged: the recovery automaton's transition and its cause.
  control::FlightMode mode_from = control::FlightMode::kNormal;
  control::FlightMode mode_to = control::FlightMode::kNormal;
  control::ModeCause mode_cause = control::ModeCause::kNone;
  /// kCollision: the impact's peak horizontal residual [m/s^2] and velocity change [m/s];
  /// kModeChanged into RECOVERY from IDLING: the guard's value.
  float peak_m_s2 = 0.0F;
  float delta_v_m_s = 0.0F;
  /// 0, 1, 2, ... in the order the loop core published its events since its start (set by the
  /// core's sink, EventNumberingSink): an event lost on the way (the ring full, DDS down) is a
  /// gap in the numbers downstream (Event_.seq, the recorder's events file).
  std::uint64_t seq = 0;
};

struct Record {
  enum class Kind : std::uint8_t { kCycle, kEvent } kind = Kind::kCycle;
  union {
    CycleRecord cycle;
    EventRecord event;
  };
  Record() : cycle{} {}
  static Record of(const CycleRecord& c) {
    Record r;
    r.kind = Kind::kCycle;
    r.cycle = c;
    return r;
  }
  static Record of(const EventRecord& e) {
    Record r;
    r.kind = Kind::kEvent;
    r.event = e;
    return r;
  }
};
static_assert(std::is_trivially_copyable_v<CycleRecord>);
// The ring's slot is the larger of the two: the loop's memory is ring_capacity times this.
static_assert(sizeof(CycleRecord) <= 768);
static_assert(std::is_trivially_copyable_v<EventRecord>);
static_assert(std::is_trivially_copyable_v<Record>);

const char* toString(VehicleState state) noexcept;
const char* toString(EventKind kind) noexcept;
const char* toString(Reason reason) noexcept;
const char* toString(ImuStatus status) noexcept;

}  // namespace qrecover::daemon
