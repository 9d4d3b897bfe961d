#pragma once
// The vehicle's automaton, DISARMED / ARMED / FAILSAFE / KILLED, as explicit tables: one of
// transitions (trigger, source states, outcome, target, cause, guard) and one of states (whether
// the motors may turn, the NodeStatus health, the entry action). Every transition publishes a
// kStateChanged event with its cause; every operator command gets a kCommandAccepted or
// kCommandRefused reply carrying its request_id. No clock, no I/O: time and observations come in
// as arguments, so the tables can be proven one row at a time.
//
// The transitions, one row each: kTransitions in VehicleStateMachine.cpp; as a table for
// readers: docs/ARCHITECTURE.md, "The two automata".
//
// FAILSAFE is left only by disarm or kill: a setpoint stream or an ESC that comes back does not
// re-arm on its own, because the operator has not seen what went wrong. Arm in FAILSAFE is
// refused with kAlreadyArmed (the motors are still armed).
#include <cstddef>
#include <cstdint>

#include "daemon/core/Ports.hpp"
#include "records/Command.hpp"
#include "records/Records.hpp"

namespace qrecover::daemon {

/// What makes the automaton move: the operator's commands and the loop's own observations.
enum class Trigger : std::uint8_t {
  kArm,
  kDisarm,
  kKill,
  kSetpointTimeout,   ///< the setpoint stream, once started, stopped
  kEscStale,          ///< at least one ESC reports no esc.Status
  kImuLost,           ///< the IMU stopped delivering samples (the driver is resetting it)
  kShutdown,          ///< SIGTERM/SIGINT: LoopCore::shutdown()
  kResumeInFlight,    ///< the shell's start-up command: the predecessor died armed in flight
  kResumeInFailsafe,  ///< the same, the predecessor in FAILSAFE
  kCount,
};

/// What the guards look at, observed by the loop this cycle.
struct VehicleInputs {
  std::uint8_t esc_stale_mask = 0;     ///< bit i: motor i+1 stale
  std::uint8_t esc_error_mask = 0;     ///< bit i: motor i+1 reported new errors recently
  bool foreign_master_recent = false;  ///< another node sent RawCommand within the hold-off
  bool bus_listening = false;          ///< the ESC bus not yet heard quiet: the loop is silent
  bool imu_ready = false;              ///< IMU running, gyro bias measured, attitude initialised
};

/// What the entry actions of this cycle's transitions asked the loop to do; the loop takes them
/// once per cycle (takeEntryActions) after the state machine stage.
struct EntryActions {
  /// Send ArmingStatus now, out of schedule, so the ESCs learn of the change at once rather than
  /// up to a period later.
  bool announce_arming = false;
  /// Hold every motor at zero for a few cycles: AM32 spins only after ArmingStatus 255 followed by
  /// a zero command.
  bool zero_all_motors = false;
};

/// NodeStatus health the daemon reports in a state (uavcan.protocol.NodeStatus health values).
enum class NodeHealth : std::uint8_t { kOk = 0, kWarning = 1 };

class VehicleStateMachine {
 public:
  enum class Outcome : std::uint8_t {
    kTransition,  ///< to `to`, if the guard passes (else refused with the guard's reason)
    kStay,        ///< accepted, state unchanged (kill while KILLED)
    kRefuse,      ///< refused with `reason`
  };
  /// Returns Reason::kNone to let the transition happen, else why it may not.
  using Guard = Reason (*)(const VehicleInputs& inputs, bool shut_down) noexcept;
  using EntryAction = void (*)(EntryActions& actions) noexcept;

  /// Bit (1 << state) for each source state a rule applies in.
  using StateSet = std::uint8_t;

  struct TransitionRule {
    Trigger trigger;
    StateSet from;
    Outcome outcome;
    VehicleState to;  ///< kTransition only
    Reason reason;    ///< kTransition: the cause in the event; kRefuse: the refusal reason
    Guard guard;      ///< nullptr: always passes
  };

  struct StateRule {
    VehicleState state;
    bool motors_enabled;  ///< ESCs armed and commanded (idle or above), else zero commands
    NodeHealth health;
    EntryAction on_entry;  ///< nullptr: nothing
  };

  VehicleStateMachine() noexcept = default;

  /// An operator command (kArm, kDisarm or kKill; a kSetpoint is not the automaton's and is
  /// ignored) received at `now_ns`. Publishes the reply and any state event to `sink`.
  void handleCommand(const Command& command, const VehicleInputs& inputs, std::int64_t now_ns,
                     OutputSink& sink) noexcept;

  /// An observation of the loop (kSetpointTimeout, kEscStale, kShutdown). One without a rule for
  /// the current state is ignored: a stale ESC while DISARMED changes nothing.
  void handleObservation(Trigger trigger, const VehicleInputs& inputs, std::int64_t now_ns,
                         OutputSink& sink, std::uint8_t motor = 0) noexcept;

  [[nodiscard]] VehicleState state() const noexcept { return state_; }
  [[nodiscard]] bool motorsEnabled() const noexcept;
  [[nodiscard]] NodeHealth health() const noexcept;
  [[nodiscard]] bool shutDown() const noexcept { return shut_down_; }

  /// The entry actions requested since the last call, and clears them.
  EntryActions takeEntryActions() noexcept;

  /// The first rule for (trigger, state), or nullptr; public so the tests can walk the table.
  [[nodiscard]] static const TransitionRule* findRule(Trigger trigger, VehicleState state) noexcept;
  [[nodiscard]] static const StateRule& stateRule(VehicleState state) noexcept;

  /// What would keep `kArm` (or a resume) from arming now: Reason::kNone if nothing.
  /// The loop core asks before it retries a pending resume, so that waiting for the IMU and the
  /// ESCs does not publish a refusal every cycle.
  [[nodiscard]] Reason armBlockedBy(const VehicleInputs& inputs) const noexcept;

 private:
  // Applies the rule for `trigger`; returns the refusal reason, or kNone when it transitioned,
  // stayed, or (observations) found no rule.
  Reason apply(Trigger trigger, const VehicleInputs& inputs, std::int64_t now_ns,
               std::uint32_t request_id, std::uint8_t motor, OutputSink& sink) noexcept;

  VehicleState state_ = VehicleState::kDisarmed;
  bool shut_down_ = false;
  EntryActions pending_actions_{};
};

}  // namespace qrecover::daemon
