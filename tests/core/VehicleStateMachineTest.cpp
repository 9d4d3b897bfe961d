// The automaton's tables, row by row, without a loop around them.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "daemon/core/VehicleStateMachine.hpp"
#include "records/Records.hpp"

namespace qrecover::daemon {
namespace {

class Events final : public OutputSink {
 public:
  void publish(const Record& record) noexcept override { events.push_back(record.event); }
  std::vector<EventRecord> events;
};

constexpr std::array kStates{VehicleState::kDisarmed, VehicleState::kArmed, VehicleState::kFailsafe,
                             VehicleState::kKilled};

constexpr VehicleInputs kHealthy{.imu_ready = true};

Command command(CommandKind kind, std::uint32_t id = 0) {
  return Command{.kind = kind, .request_id = id};
}

/// A machine brought into `state` by the shortest command path.
VehicleStateMachine machineIn(VehicleState state) {
  VehicleStateMachine machine;
  Events ignored;
  switch (state) {
    case VehicleState::kDisarmed:
      break;
    case VehicleState::kArmed:
      machine.handleCommand(command(CommandKind::kArm), kHealthy, 0, ignored);
      break;
    case VehicleState::kFailsafe:
      machine.handleCommand(command(CommandKind::kArm), kHealthy, 0, ignored);
      machine.handleObservation(Trigger::kSetpointTimeout, kHealthy, 0, ignored);
      break;
    case VehicleState::kKilled:
      machine.handleCommand(command(CommandKind::kKill), kHealthy, 0, ignored);
      break;
  }
  (void)machine.takeEntryActions();
  EXPECT_EQ(machine.state(), state);
  return machine;
}

TEST(VehicleStateMachine, EveryCommandHasARuleInEveryState) {
  for (const Trigger trigger : {Trigger::kArm, Trigger::kDisarm, Trigger::kKill,
                                Trigger::kResumeInFlight, Trigger::kResumeInFailsafe}) {
    for (const VehicleState state : kStates) {
      EXPECT_NE(VehicleStateMachine::findRule(trigger, state), nullptr)
          << static_cast<int>(trigger) << " in " << toString(state);
    }
  }
}

TEST(VehicleStateMachine, EveryCommandInEveryStateGetsExactlyOneReply) {
  for (const CommandKind kind : {CommandKind::kArm, CommandKind::kDisarm, CommandKind::kKill}) {
    for (const VehicleState state : kStates) {
      VehicleStateMachine machine = machineIn(state);
      Events sink;
      machine.handleCommand(command(kind, 77), kHealthy, 5, sink);
      std::size_t replies = 0;
      for (const EventRecord& e : sink.events) {
        if (e.kind == EventKind::kCommandAccepted || e.kind == EventKind::kCommandRefused) {
          ++replies;
          EXPECT_EQ(e.request_id, 77U);
          EXPECT_EQ(e.from, state);
          EXPECT_EQ(e.to, machine.state());
        }
      }
      EXPECT_EQ(replies, 1U) << toString(state);
    }
  }
}

TEST(VehicleStateMachine, TransitionsAndRefusals) {
  struct Case {
    VehicleState from;
    CommandKind command;
    VehicleState to;
    Reason refused;  // kNone: accepted
  };
  const std::array<Case, 12> cases{{
      {VehicleState::kDisarmed, CommandKind::kArm, VehicleState::kArmed, Reason::kNone},
      {VehicleState::kArmed, CommandKind::kArm, VehicleState::kArmed, Reason::kAlreadyArmed},
      {VehicleState::kFailsafe, CommandKind::kArm, VehicleState::kFailsafe, Reason::kAlreadyArmed},
      {VehicleState::kKilled, CommandKind::kArm, VehicleState::kKilled, Reason::kKilled},
      {VehicleState::kDisarmed, CommandKind::kDisarm, VehicleState::kDisarmed, Reason::kNotArmed},
      {VehicleState::kArmed, CommandKind::kDisarm, VehicleState::kDisarmed, Reason::kNone},
      {VehicleState::kFailsafe, CommandKind::kDisarm, VehicleState::kDisarmed, Reason::kNone},
      {VehicleState::kKilled, CommandKind::kDisarm, VehicleState::kDisarmed, Reason::kNone},
      {VehicleState::kDisarmed, CommandKind::kKill, VehicleState::kKilled, Reason::kNone},
      {VehicleState::kArmed, CommandKind::kKill, VehicleState::kKilled, Reason::kNone},
      {VehicleState::kFailsafe, CommandKind::kKill, VehicleState::kKilled, Reason::kNone},
      {VehicleState::kKilled, CommandKind::kKill, VehicleState::kKilled, Reason::kNone},
  }};
  for (const Case& c : cases) {
    VehicleStateMachine machine = machineIn(c.from);
    Events sink;
    machine.handleCommand(command(c.command, 9), kHealthy, 1'000, sink);
    EXPECT_EQ(machine.state(), c.to) << toString(c.from);
    ASSERT_FALSE(sink.events.empty());
    const EventRecord& reply = sink.events.back();
    if (c.refused == Reason::kNone) {
      EXPECT_EQ(reply.kind, EventKind::kCommandAccepted);
    } else {
      EXPECT_EQ(reply.kind, EventKind::kCommandRefused);
      EXPECT_EQ(reply.reason, c.refused);
    }
    const bool transitions = c.from != c.to;
    ASSERT_EQ(sink.events.size(), transitions ? 2U : 1U) << toString(c.from);
    if (transitions) {
      EXPECT_EQ(sink.events[0].kind, EventKind::kStateChanged);
      EXPECT_EQ(sink.events[0].from, c.from);
      EXPECT_EQ(sink.events[0].to, c.to);
      EXPECT_EQ(sink.events[0].reason, Reason::kOperator);
      EXPECT_EQ(sink.events[0].request_id, 9U);
      EXPECT_EQ(sink.events[0].time_ns, 1'000);
    }
  }
}

TEST(VehicleStateMachine, ArmGuardsGiveTheirReasons) {
  {
    VehicleStateMachine machine;
    Events sink;
    machine.handleCommand(
        command(CommandKind::kArm),
        VehicleInputs{.esc_stale_mask = 0b1010, .foreign_master_recent = true, .imu_ready = true},
        0, sink);
    EXPECT_EQ(machine.state(), VehicleState::kDisarmed);
    ASSERT_EQ(sink.events.size(), 1U);
    EXPECT_EQ(sink.events[0].reason, Reason::kEscStale);
    EXPECT_EQ(sink.events[0].motor, 2U);  // the first stale one
    EXPECT_EQ(sink.events[0].value, 0b1010U);
  }
  {
    VehicleStateMachine machine;
    Events sink;
    machine.handleCommand(
        command(CommandKind::kArm),
        VehicleInputs{.esc_stale_mask = 0, .foreign_master_recent = true, .imu_ready = true}, 0,
        sink);
    ASSERT_EQ(sink.events.size(), 1U);
    EXPECT_EQ(sink.events[0].reason, Reason::kForeignMaster);
  }
  {
    // Listen before talking: a loop that has not heard the bus quiet yet may not take the ESCs.
    VehicleStateMachine machine;
    Events sink;
    machine.handleCommand(command(CommandKind::kArm),
                          VehicleInputs{.bus_listening = true, .imu_ready = true}, 0, sink);
    EXPECT_EQ(machine.state(), VehicleState::kDisarmed);
    ASSERT_EQ(sink.events.size(), 1U);
    EXPECT_EQ(sink.events[0].reason, Reason::kBusListening);
  }
  {
    // Without an attitude nothing may spin: the IMU guard comes first.
    VehicleStateMachine machine;
    Events sink;
    machine.handleCommand(command(CommandKind::kArm), VehicleInputs{.imu_ready = false}, 0, sink);
    EXPECT_EQ(machine.state(), VehicleState::kDisarmed);
    ASSERT_EQ(sink.events.size(), 1U);
    EXPECT_EQ(sink.events[0].reason, Reason::kImuNotReady);
  }
  {
    VehicleStateMachine machine;
    Events sink;
    machine.handleObservation(Trigger::kShutdown, kHealthy, 0, sink);
    EXPECT_TRUE(sink.events.empty());  // already DISARMED: no transition
    machine.handleCommand(command(CommandKind::kArm), kHealthy, 0, sink);
    ASSERT_EQ(sink.events.size(), 1U);
    EXPECT_EQ(sink.events[0].reason, Reason::kShutdown);
  }
}

TEST(VehicleStateMachine, ObservationsMoveOnlyAnArmedVehicle) {
  for (const Trigger trigger : {Trigger::kSetpointTimeout, Trigger::kEscStale, Trigger::kImuLost}) {
    for (const VehicleState state : kStates) {
      VehicleStateMachine machine = machineIn(state);
      Events sink;
      machine.handleObservation(trigger, kHealthy, 0, sink, 3);
      if (state == VehicleState::kArmed) {
        EXPECT_EQ(machine.state(), VehicleState::kFailsafe);
        ASSERT_EQ(sink.events.size(), 1U);
        const Reason expected = trigger == Trigger::kEscStale  ? Reason::kEscStale
                                : trigger == Trigger::kImuLost ? Reason::kImuLost
                                                               : Reason::kSetpointTimeout;
        EXPECT_EQ(sink.events[0].reason, expected);
        EXPECT_EQ(sink.events[0].motor, 3U);
      } else {
        EXPECT_EQ(machine.state(), state);
        EXPECT_TRUE(sink.events.empty());
      }
    }
  }
}

TEST(VehicleStateMachine, ShutdownDisarmsFromEveryState) {
  for (const VehicleState state : kStates) {
    VehicleStateMachine machine = machineIn(state);
    Events sink;
    machine.handleObservation(Trigger::kShutdown, kHealthy, 0, sink);
    EXPECT_EQ(machine.state(), VehicleState::kDisarmed);
    EXPECT_TRUE(machine.shutDown());
    if (state != VehicleState::kDisarmed) {
      ASSERT_EQ(sink.events.size(), 1U);
      EXPECT_EQ(sink.events[0].reason, Reason::kShutdown);
    }
  }
}

TEST(VehicleStateMachine, EntryActions) {
  VehicleStateMachine machine;
  Events sink;
  machine.handleCommand(command(CommandKind::kArm), kHealthy, 0, sink);
  EntryActions actions = machine.takeEntryActions();
  EXPECT_TRUE(actions.announce_arming);
  EXPECT_TRUE(actions.zero_all_motors);
  actions = machine.takeEntryActions();  // taken: cleared
  EXPECT_FALSE(actions.announce_arming);

  machine.handleObservation(Trigger::kEscStale, kHealthy, 0, sink);
  actions = machine.takeEntryActions();
  EXPECT_FALSE(actions.announce_arming);  // FAILSAFE: the ESCs stay armed, nothing to tell
  EXPECT_EQ(machine.health(), NodeHealth::kWarning);
  EXPECT_TRUE(machine.motorsEnabled());

  machine.handleCommand(command(CommandKind::kKill), kHealthy, 0, sink);
  actions = machine.takeEntryActions();
  EXPECT_TRUE(actions.announce_arming);
  EXPECT_FALSE(actions.zero_all_motors);
  EXPECT_FALSE(machine.motorsEnabled());
}

TEST(VehicleStateMachine, StateTableMotorsAndHealth) {
  EXPECT_FALSE(VehicleStateMachine::stateRule(VehicleState::kDisarmed).motors_enabled);
  EXPECT_TRUE(VehicleStateMachine::stateRule(VehicleState::kArmed).motors_enabled);
  EXPECT_TRUE(VehicleStateMachine::stateRule(VehicleState::kFailsafe).motors_enabled);
  EXPECT_FALSE(VehicleStateMachine::stateRule(VehicleState::kKilled).motors_enabled);
  for (const VehicleState state : kStates) {
    EXPECT_EQ(VehicleStateMachine::stateRule(state).state, state);
    EXPECT_EQ(VehicleStateMachine::stateRule(state).health,
              state == VehicleState::kFailsafe ? NodeHealth::kWarning : NodeHealth::kOk);
  }
}

TEST(Records, EveryEnumeratorHasItsOwnName) {
  std::set<std::string> names;
  for (const VehicleState state : kStates) {
    EXPECT_STRNE(toString(state), "?");
    names.insert(toString(state));
  }
  EXPECT_EQ(names.size(), kStates.size());
  names.clear();
  for (int k = 0; k <= static_cast<int>(EventKind::kSetpointStreamStarted); ++k) {
    const char* name = toString(static_cast<EventKind>(k));
    EXPECT_STRNE(name, "?") << k;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(EventKind::kSetpointStreamStarted) + 1U);
  names.clear();
  for (int r = 0; r <= static_cast<int>(Reason::kInvalidSetpoint); ++r) {
    const char* name = toString(static_cast<Reason>(r));
    EXPECT_STRNE(name, "?") << r;
    names.insert(name);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(Reason::kInvalidSetpoint) + 1U);
  EXPECT_STREQ(toString(static_cast<VehicleState>(200)), "?");
}

TEST(VehicleStateMachine, ResumeInFlightArmsOnlyFromDisarmedThroughTheArmGuard) {
  struct Case {
    VehicleState from;
    VehicleInputs inputs;
    VehicleState to;
    Reason refused;  // kNone: accepted
  };
  const std::array<Case, 6> cases{{
      {VehicleState::kDisarmed, kHealthy, VehicleState::kArmed, Reason::kNone},
      {VehicleState::kDisarmed, VehicleInputs{}, VehicleState::kDisarmed, Reason::kImuNotReady},
      {VehicleState::kDisarmed, VehicleInputs{.esc_stale_mask = 1, .imu_ready = true},
       VehicleState::kDisarmed, Reason::kEscStale},
      {VehicleState::kArmed, kHealthy, VehicleState::kArmed, Reason::kAlreadyArmed},
      {VehicleState::kFailsafe, kHealthy, VehicleState::kFailsafe, Reason::kAlreadyArmed},
      {VehicleState::kKilled, kHealthy, VehicleState::kKilled, Reason::kKilled},
  }};
  for (const Case& c : cases) {
    VehicleStateMachine machine = machineIn(c.from);
    EXPECT_EQ(machine.armBlockedBy(c.inputs) == Reason::kNone,
              c.inputs.imu_ready && c.inputs.esc_stale_mask == 0);
    Events sink;
    machine.handleCommand(command(CommandKind::kResumeInFlight), c.inputs, 2'000, sink);
    EXPECT_EQ(machine.state(), c.to) << toString(c.from);
    ASSERT_FALSE(sink.events.empty());
    const EventRecord& reply = sink.events.back();
    if (c.refused == Reason::kNone) {
      ASSERT_EQ(sink.events.size(), 2U);
      EXPECT_EQ(sink.events[0].kind, EventKind::kStateChanged);
      EXPECT_EQ(sink.events[0].reason, Reason::kResumedInFlight);
      EXPECT_EQ(reply.kind, EventKind::kCommandAccepted);
      EXPECT_EQ(reply.reason, Reason::kResumedInFlight);
      // The same entry actions as an operator's arm: announce, then zero commands.
      const EntryActions actions = machine.takeEntryActions();
      EXPECT_TRUE(actions.announce_arming);
      EXPECT_TRUE(actions.zero_all_motors);
    } else {
      ASSERT_EQ(sink.events.size(), 1U);
      EXPECT_EQ(reply.kind, EventKind::kCommandRefused);
      EXPECT_EQ(reply.reason, c.refused);
    }
  }
  // After shutdown nothing arms, a resume neither.
  VehicleStateMachine machine;
  Events sink;
  machine.handleObservation(Trigger::kShutdown, kHealthy, 0, sink);
  EXPECT_EQ(machine.armBlockedBy(kHealthy), Reason::kShutdown);
  machine.handleCommand(command(CommandKind::kResumeInFlight), kHealthy, 1, sink);
  EXPECT_EQ(machine.state(), VehicleState::kDisarmed);
}

// A restart never turns FAILSAFE into ARMED: the FAILSAFE resume enters FAILSAFE, through the
// same guard, from DISARMED only.
TEST(VehicleStateMachine, ResumeInFailsafeEntersFailsafeOnlyFromDisarmed) {
  Events sink;
  VehicleStateMachine machine;
  machine.handleCommand(command(CommandKind::kResumeInFailsafe), VehicleInputs{}, 1, sink);
  EXPECT_EQ(machine.state(), VehicleState::kDisarmed);
  EXPECT_EQ(sink.events.back().reason, Reason::kImuNotReady);
  machine.handleCommand(command(CommandKind::kResumeInFailsafe), kHealthy, 2, sink);
  EXPECT_EQ(machine.state(), VehicleState::kFailsafe);
  ASSERT_GE(sink.events.size(), 2U);
  const EventRecord& change = sink.events[sink.events.size() - 2];
  EXPECT_EQ(change.kind, EventKind::kStateChanged);
  EXPECT_EQ(change.to, VehicleState::kFailsafe);
  EXPECT_EQ(change.reason, Reason::kResumedInFlight);
  EXPECT_EQ(sink.events.back().reason, Reason::kResumedInFlight);
  for (const VehicleState from :
       {VehicleState::kArmed, VehicleState::kFailsafe, VehicleState::kKilled}) {
    VehicleStateMachine other = machineIn(from);
    other.handleCommand(command(CommandKind::kResumeInFailsafe), kHealthy, 3, sink);
    EXPECT_EQ(other.state(), from) << toString(from);
    EXPECT_EQ(sink.events.back().kind, EventKind::kCommandRefused) << toString(from);
  }
}

}  // namespace
}  // namespace qrecover::daemon
