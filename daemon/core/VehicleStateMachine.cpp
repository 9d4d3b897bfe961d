#include "daemon/core/VehicleStateMachine.hpp"

#include <array>
#include <bit>

namespace qrecover::daemon {
namespace {

using Rule = VehicleStateMachine::TransitionRule;
using Outcome = VehicleStateMachine::Outcome;
using StateSet = VehicleStateMachine::StateSet;

constexpr StateSet in(VehicleState state) noexcept {
  return static_cast<StateSet>(1U << static_cast<unsigned>(state));
}
constexpr StateSet in(VehicleState a, VehicleState b) noexcept {
  return static_cast<StateSet>(in(a) | in(b));
}
constexpr StateSet in(VehicleState a, VehicleState b, VehicleState c) noexcept {
  return static_cast<StateSet>(in(a) | in(b) | in(c));
}

constexpr VehicleState kDisarmed = VehicleState::kDisarmed;
constexpr VehicleState kArmed = VehicleState::kArmed;
constexpr VehicleState kFailsafe = VehicleState::kFailsafe;
constexpr VehicleState kKilled = VehicleState::kKilled;
constexpr std::size_t kStateCount = 4;

// Arming needs an attitude (the IMU running, its gyro bias measured at rest), every ESC reporting
// (an ESC we cannot hear may not be spinning when told to, or may be someone else's) and nobody
// else commanding them (two masters fight over the throttle). The foreign-master hold-off itself is
// measured by the loop; here it is one bit.
Reason armGuard(const VehicleInputs& inputs, bool shut_down) noexcept {
  if (shut_down) {
    return Reason::kShutdown;
  }
  if (!inputs.imu_ready) {
    return Reason::kImuNotReady;
  }
  if (inputs.esc_stale_mask != 0) {
    return Reason::kEscStale;
  }
  if (inputs.esc_error_mask != 0) {
    return Reason::kEscErrors;
  }
  if (inputs.foreign_master_recent) {
    return Reason::kForeignMaster;
  }
  if (inputs.bus_listening) {
    return Reason::kBusListening;  // a master that has not listened yet may not take the ESCs
  }
  return Reason::kNone;
}

void announceArming(EntryActions& actions) noexcept {
  actions.announce_arming = true;
}
void announceArmingAndZeroMotors(EntryActions& actions) noexcept {
  actions.announce_arming = true;
  actions.zero_all_motors = true;
}

// The first matching row wins. Rows of one trigger cover every state, except for observations,
// whose missing rows mean "ignored in that state". Kept as an aligned table (clang-format off):
// it is read by column.
// clang-format off
constexpr std::array<Rule, 18> kTransitions{{
  // trigger                 from                           outcome               to         reason                 guard
  {Trigger::kArm,            in(kKilled),                   Outcome::kRefuse,     kKilled,   Reason::kKilled,       nullptr},
  {Trigger::kArm,            in(kArmed, kFailsafe),         Outcome::kRefuse,     kArmed,    Reason::kAlreadyArmed, nullptr},
  {Trigger::kArm,            in(kDisarmed),                 Outcome::kTransition, kArmed,    Reason::kOperator,     &armGuard},

  {Trigger::kDisarm,         in(kDisarmed),                 Outcome::kRefuse,     kDisarmed, Reason::kNotArmed,     nullptr},
  {Trigger::kDisarm,         in(kArmed, kFailsafe, kKilled), Outcome::kTransition, kDisarmed, Reason::kOperator,    nullptr},

  // Kill is never refused: it is the operator's last resort.
  {Trigger::kKill,           in(kKilled),                   Outcome::kStay,       kKilled,   Reason::kOperator,     nullptr},
  {Trigger::kKill,           in(kDisarmed, kArmed, kFailsafe), Outcome::kTransition, kKilled, Reason::kOperator,    nullptr},

  {Trigger::kSetpointTimeout, in(kArmed),                   Outcome::kTransition, kFailsafe, Reason::kSetpointTimeout, nullptr},

  // A stale ESC while armed: FAILSAFE, which keeps every motor at idle rather than stopping them.
  // On the ground idle is harmless and the operator disarms; in the air stopping the other three
  // motors would drop the vehicle, and we do not know whether the silent ESC still spins its
  // motor (a lost status line is more likely than a lost ESC). The recovery issue refines the
  // in-air reaction (e.g. flight on three motors).
  {Trigger::kEscStale,       in(kArmed),                    Outcome::kTransition, kFailsafe, Reason::kEscStale,     nullptr},

  // The IMU lost while armed (the driver resetting it, a frozen sensor): FAILSAFE at idle, for the
  // same reasons as a stale ESC; the recovery issue refines the in-air reaction.
  {Trigger::kImuLost,        in(kArmed),                    Outcome::kTransition, kFailsafe, Reason::kImuLost,      nullptr},

  {Trigger::kShutdown,       in(kArmed, kFailsafe, kKilled), Outcome::kTransition, kDisarmed, Reason::kShutdown,    nullptr},
  {Trigger::kShutdown,       in(kDisarmed),                 Outcome::kStay,       kDisarmed, Reason::kShutdown,     nullptr},

  // A restarted daemon taking over a vehicle in flight: the arm guard (IMU, ESCs, no other master),
  // and never over an operator's kill or a vehicle already armed.
  {Trigger::kResumeInFlight, in(kKilled),                   Outcome::kRefuse,     kKilled,   Reason::kKilled,       nullptr},
  {Trigger::kResumeInFlight, in(kArmed, kFailsafe),         Outcome::kRefuse,     kArmed,    Reason::kAlreadyArmed, nullptr},
  {Trigger::kResumeInFlight, in(kDisarmed),                 Outcome::kTransition, kArmed,    Reason::kResumedInFlight, &armGuard},
  // A predecessor in FAILSAFE: FAILSAFE again (the level descent), under the same guard.
  {Trigger::kResumeInFailsafe, in(kKilled),                 Outcome::kRefuse,     kKilled,   Reason::kKilled,       nullptr},
  {Trigger::kResumeInFailsafe, in(kArmed, kFailsafe),       Outcome::kRefuse,     kArmed,    Reason::kAlreadyArmed, nullptr},
  {Trigger::kResumeInFailsafe, in(kDisarmed),               Outcome::kTransition, kFailsafe, Reason::kResumedInFlight, &armGuard},
}};
// clang-format on

// Indexed by VehicleState.
// clang-format off
constexpr std::array<VehicleStateMachine::StateRule, kStateCount> kStates{{
  // state     motors enabled  NodeStatus health     entry action
  {kDisarmed,  false,          NodeHealth::kOk,      &announceArming},
  {kArmed,     true,           NodeHealth::kOk,      &announceArmingAndZeroMotors},
  {kFailsafe,  true,           NodeHealth::kWarning, nullptr},
  {kKilled,    false,          NodeHealth::kOk,      &announceArming},
}};
// clang-format on

constexpr bool statesIndexedByValue() {
  for (std::size_t i = 0; i < kStates.size(); ++i) {
    if (static_cast<std::size_t>(kStates[i].state) != i) {
      return false;
    }
  }
  return true;
}
static_assert(statesIndexedByValue(), "kStates must be indexed by VehicleState");

// Every operator command has an answer in every state: no command is silently dropped.
constexpr bool commandsCoverEveryState() {
  for (const Trigger trigger : {Trigger::kArm, Trigger::kDisarm, Trigger::kKill,
                                Trigger::kResumeInFlight, Trigger::kResumeInFailsafe}) {
    for (std::size_t s = 0; s < kStateCount; ++s) {
      bool covered = false;
      for (const Rule& rule : kTransitions) {
        covered = covered || (rule.trigger == trigger && (rule.from & (1U << s)) != 0);
      }
      if (!covered) {
        return false;
      }
    }
  }
  return true;
}
static_assert(commandsCoverEveryState(), "an operator command lacks a rule in some state");

Trigger triggerOf(CommandKind kind) noexcept {
  switch (kind) {
    case CommandKind::kArm:
      return Trigger::kArm;
    case CommandKind::kDisarm:
      return Trigger::kDisarm;
    case CommandKind::kKill:
      return Trigger::kKill;
    case CommandKind::kResumeInFlight:
      return Trigger::kResumeInFlight;
    case CommandKind::kResumeInFailsafe:
      return Trigger::kResumeInFailsafe;
    case CommandKind::kSetpoint:
      break;
  }
  return Trigger::kCount;
}

std::uint8_t firstMotorOf(std::uint8_t mask) noexcept {
  return mask == 0 ? std::uint8_t{0}
                   : static_cast<std::uint8_t>(std::countr_zero(static_cast<unsigned>(mask)) + 1);
}

}  // namespace

const VehicleStateMachine::TransitionRule* VehicleStateMachine::findRule(
    Trigger trigger, VehicleState state) noexcept {
  for (const Rule& rule : kTransitions) {
    if (rule.trigger == trigger && (rule.from & in(state)) != 0) {
      return &rule;
    }
  }
  return nullptr;
}

const VehicleStateMachine::StateRule& VehicleStateMachine::stateRule(VehicleState state) noexcept {
  return kStates[static_cast<std::size_t>(state)];
}

Reason VehicleStateMachine::armBlockedBy(const VehicleInputs& inputs) const noexcept {
  return armGuard(inputs, shut_down_);
}

bool VehicleStateMachine::motorsEnabled() const noexcept {
  return stateRule(state_).motors_enabled;
}

NodeHealth VehicleStateMachine::health() const noexcept {
  return stateRule(state_).health;
}

EntryActions VehicleStateMachine::takeEntryActions() noexcept {
  const EntryActions actions = pending_actions_;
  pending_actions_ = {};
  return actions;
}

void VehicleStateMachine::handleCommand(const Command& command, const VehicleInputs& inputs,
                                        std::int64_t now_ns, OutputSink& sink) noexcept {
  const Trigger trigger = triggerOf(command.kind);
  if (trigger == Trigger::kCount) {
    return;
  }
  const VehicleState before = state_;
  const Reason refused = apply(trigger, inputs, now_ns, command.request_id, 0, sink);
  EventRecord reply{
      .time_ns = now_ns,
      .kind = refused == Reason::kNone ? EventKind::kCommandAccepted : EventKind::kCommandRefused,
      .reason = refused != Reason::kNone ? refused
                : trigger == Trigger::kResumeInFlight || trigger == Trigger::kResumeInFailsafe
                    ? Reason::kResumedInFlight
                    : Reason::kOperator,
      .from = before,
      .to = state_,
      .motor = 0,
      .request_id = command.request_id,
      .value = 0};
  if (refused == Reason::kEscStale || refused == Reason::kEscErrors) {
    const std::uint8_t mask =
        refused == Reason::kEscStale ? inputs.esc_stale_mask : inputs.esc_error_mask;
    reply.motor = firstMotorOf(mask);
    reply.value = mask;
  }
  sink.publish(Record::of(reply));
}

void VehicleStateMachine::handleObservation(Trigger trigger, const VehicleInputs& inputs,
                                            std::int64_t now_ns, OutputSink& sink,
                                            std::uint8_t motor) noexcept {
  if (trigger == Trigger::kShutdown) {
    // Latched before the transition: from now on nothing arms the vehicle again.
    shut_down_ = true;
  }
  (void)apply(trigger, inputs, now_ns, 0, motor, sink);
}

Reason VehicleStateMachine::apply(Trigger trigger, const VehicleInputs& inputs, std::int64_t now_ns,
                                  std::uint32_t request_id, std::uint8_t motor,
                                  OutputSink& sink) noexcept {
  const Rule* rule = findRule(trigger, state_);
  if (rule == nullptr) {
    return Reason::kNone;
  }
  switch (rule->outcome) {
    case Outcome::kRefuse:
      return rule->reason;
    case Outcome::kStay:
      return Reason::kNone;
    case Outcome::kTransition:
      break;
  }
  if (rule->guard != nullptr) {
    const Reason blocked = rule->guard(inputs, shut_down_);
    if (blocked != Reason::kNone) {
      return blocked;
    }
  }
  const VehicleState from = state_;
  state_ = rule->to;
  sink.publish(Record::of(EventRecord{.time_ns = now_ns,
                                      .kind = EventKind::kStateChanged,
                                      .reason = rule->reason,
                                      .from = from,
                                      .to = state_,
                                      .motor = motor,
                                      .request_id = request_id,
                                      .value = 0}));
  if (const EntryAction entry = stateRule(state_).on_entry; entry != nullptr) {
    entry(pending_actions_);
  }
  return Reason::kNone;
}

}  // namespace qrecover::daemon
