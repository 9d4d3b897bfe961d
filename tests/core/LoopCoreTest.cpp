// The loop core against the real EscLink, the in-process CAN bus and four FakeEscs, on a manual
// clock: every cycle is reproducible to the nanosecond.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "can/dronecan/FrameId.hpp"
#include "can/dronecan/MessageCodec.hpp"
#include "daemon/core/LoopCore.hpp"
#include "records/Records.hpp"
#include "tests/core/CollectingSink.hpp"
#include "tests/core/LoopHarness.hpp"

namespace qrecover::daemon::test {
namespace {

using Harness = LoopHarness<CollectingSink>;

/// One message the daemon put on the bus (all of its messages are single frames).
struct Sent {
  std::int64_t time_ns = 0;
  std::uint16_t type = 0;
  dronecan::RawCommand raw{};
  std::uint8_t arming = 0;
  dronecan::NodeStatus node{};
};

std::vector<Sent> sentByDaemon(const Harness& h, std::optional<std::uint16_t> type = {}) {
  std::vector<Sent> out;
  auto& bus = const_cast<Harness&>(h).bus();
  for (const can::CanFrame& frame : bus.recorded()) {
    const auto id = dronecan::parseMessageFrameId(frame.id);
    if (!id || id->source_node_id != h.config().can.node_id ||
        (type && id->data_type_id != *type)) {
      continue;
    }
    const auto payload = std::span<const std::uint8_t>(frame.data).first(frame.dlc - 1U);
    Sent sent{.time_ns = frame.timestamp_ns, .type = id->data_type_id};
    if (id->data_type_id == dronecan::RawCommand::kDataTypeId) {
      sent.raw = dronecan::RawCommand::decode(payload).value();
    } else if (id->data_type_id == dronecan::ArmingStatus::kDataTypeId) {
      sent.arming = dronecan::ArmingStatus::decode(payload).value().status;
    } else if (id->data_type_id == dronecan::NodeStatus::kDataTypeId) {
      sent.node = dronecan::NodeStatus::decode(payload).value();
    }
    out.push_back(sent);
  }
  return out;
}

std::vector<Sent> rawCommands(const Harness& h) {
  return sentByDaemon(h, dronecan::RawCommand::kDataTypeId);
}
std::vector<Sent> armingStatuses(const Harness& h) {
  return sentByDaemon(h, dronecan::ArmingStatus::kDataTypeId);
}
std::vector<Sent> nodeStatuses(const Harness& h) {
  return sentByDaemon(h, dronecan::NodeStatus::kDataTypeId);
}

/// The command each motor got in `raw`, by its configured slot.
std::array<std::int16_t, 4> perMotor(const Harness& h, const dronecan::RawCommand& raw) {
  std::array<std::int16_t, 4> out{};
  for (std::size_t m = 0; m < 4; ++m) {
    out[m] = raw.cmd[static_cast<std::size_t>(h.config().esc.esc_index[m])];
  }
  return out;
}

std::int16_t idleOf(const config::Config& config) {
  return static_cast<std::int16_t>(std::lround(config.esc.idle_throttle * 8191.0));
}

constexpr std::array<std::int16_t, 4> kZeros{};
std::array<std::int16_t, 4> all(std::int16_t value) {
  return {value, value, value, value};
}

class LoopCoreTest : public ::testing::Test {
 protected:
  void SetUp() override { h.bus().record(true); }

  // Every transition emits its event: replaying the state events in order explains the state of
  // every CycleRecord, and each event leaves from the state the vehicle was in.
  void TearDown() override {
    VehicleState state = VehicleState::kDisarmed;
    for (const Record& r : h.sink().records()) {
      if (r.kind == Record::Kind::kEvent && r.event.kind == EventKind::kStateChanged) {
        EXPECT_EQ(r.event.from, state) << "at " << r.event.time_ns;
        EXPECT_NE(r.event.from, r.event.to);
        EXPECT_NE(r.event.reason, Reason::kNone);
        state = r.event.to;
      } else if (r.kind == Record::Kind::kCycle) {
        ASSERT_EQ(r.cycle.state, state) << "cycle " << r.cycle.cycle << " without its event";
      }
    }
    EXPECT_EQ(state, h.core().state());
  }

  std::int64_t now() { return h.clock().nowNs(); }

  /// Arms and runs until the motors are at idle.
  void armAndSettle(std::uint32_t request_id = 1) {
    h.send(CommandKind::kArm, request_id);
    h.steps(10);
    ASSERT_EQ(h.core().state(), VehicleState::kArmed);
  }

  Harness h;
};

TEST_F(LoopCoreTest, SendsExactlyOneRawCommandPerStepOver10000Steps) {
  constexpr std::int64_t kSteps = 10'000;
  h.steps(kSteps);
  const std::vector<Sent> raw = rawCommands(h);
  ASSERT_EQ(raw.size(), static_cast<std::size_t>(kSteps));
  for (std::int64_t i = 0; i < kSteps; ++i) {
    ASSERT_EQ(raw[static_cast<std::size_t>(i)].time_ns, Harness::kStartNs + i * Harness::kPeriodNs)
        << "step " << i;
    ASSERT_EQ(raw[static_cast<std::size_t>(i)].raw.count, 4U);
  }
  const std::vector<CycleRecord> cycles = h.sink().cycles();
  ASSERT_EQ(cycles.size(), static_cast<std::size_t>(kSteps));
  for (std::size_t i = 0; i < cycles.size(); ++i) {
    ASSERT_EQ(cycles[i].cycle, i);
    ASSERT_EQ(cycles[i].time_ns, Harness::kStartNs + static_cast<std::int64_t>(i) * kMs);
  }
  EXPECT_EQ(h.link().counters().raw_commands_sent, static_cast<std::uint64_t>(kSteps));
}

TEST_F(LoopCoreTest, ArmingStatusAt2HzAndNodeStatusAt1HzExactlyOver10Seconds) {
  h.steps(10'000);  // [start, start + 10 s)
  const std::vector<Sent> arming = armingStatuses(h);
  ASSERT_EQ(arming.size(), 20U);
  for (std::size_t k = 0; k < arming.size(); ++k) {
    EXPECT_EQ(arming[k].time_ns, Harness::kStartNs + static_cast<std::int64_t>(k) * 500 * kMs);
    EXPECT_EQ(arming[k].arming, dronecan::ArmingStatus::kStatusDisarmed);
  }
  const std::vector<Sent> node = nodeStatuses(h);
  ASSERT_EQ(node.size(), 10U);
  for (std::size_t k = 0; k < node.size(); ++k) {
    EXPECT_EQ(node[k].time_ns, Harness::kStartNs + static_cast<std::int64_t>(k) * kS);
    EXPECT_EQ(node[k].node.uptime_sec, k);
    EXPECT_EQ(node[k].node.health, dronecan::NodeStatus::Health::kOk);
    EXPECT_EQ(node[k].node.mode, dronecan::NodeStatus::Mode::kOperational);
  }
}

TEST_F(LoopCoreTest, BroadcastsDoNotBurstToCatchUpAfterAStall) {
  h.steps(10);
  h.clock().advance(3 * kS);  // the loop stalled for six ArmingStatus periods
  const std::int64_t stalled_at = now();
  h.step();
  std::size_t arming_at_stall = 0;
  for (const Sent& s : armingStatuses(h)) {
    arming_at_stall += s.time_ns == stalled_at ? 1U : 0U;
  }
  std::size_t node_at_stall = 0;
  for (const Sent& s : nodeStatuses(h)) {
    node_at_stall += s.time_ns == stalled_at ? 1U : 0U;
  }
  EXPECT_EQ(arming_at_stall, 1U);
  EXPECT_EQ(node_at_stall, 1U);
  // And the schedule continues a period after the late one.
  h.steps(500);
  EXPECT_EQ(armingStatuses(h).back().time_ns, stalled_at + 500 * kMs);
}

TEST_F(LoopCoreTest, ZeroCommandsWhileDisarmedIdleWhileArmed) {
  h.steps(200);
  for (const Sent& s : rawCommands(h)) {
    ASSERT_EQ(perMotor(h, s.raw), kZeros);
  }
  const std::int64_t armed_at = now();
  h.send(CommandKind::kArm, 7);
  h.steps(100);

  const auto changed = h.sink().events(EventKind::kStateChanged);
  ASSERT_EQ(changed.size(), 1U);
  EXPECT_EQ(changed[0].from, VehicleState::kDisarmed);
  EXPECT_EQ(changed[0].to, VehicleState::kArmed);
  EXPECT_EQ(changed[0].reason, Reason::kOperator);
  EXPECT_EQ(changed[0].request_id, 7U);
  EXPECT_EQ(changed[0].time_ns, armed_at);
  const auto accepted = h.sink().events(EventKind::kCommandAccepted);
  ASSERT_EQ(accepted.size(), 1U);
  EXPECT_EQ(accepted[0].request_id, 7U);

  // ArmingStatus 255 goes out in the arming cycle, not at the next 2 Hz slot.
  const auto arming = armingStatuses(h);
  const auto armed_status = std::find_if(arming.begin(), arming.end(), [](const Sent& s) {
    return s.arming == dronecan::ArmingStatus::kStatusFullyArmed;
  });
  ASSERT_NE(armed_status, arming.end());
  EXPECT_EQ(armed_status->time_ns, armed_at);

  // Zero for the arming cycle and the next (a zero after ArmingStatus 255), idle from then on.
  const std::int16_t idle = idleOf(h.config());
  EXPECT_EQ(idle, 491);
  for (const Sent& s : rawCommands(h)) {
    if (s.time_ns < armed_at + 2 * kMs) {
      ASSERT_EQ(perMotor(h, s.raw), kZeros) << s.time_ns - armed_at;
    } else {
      ASSERT_EQ(perMotor(h, s.raw), all(idle)) << s.time_ns - armed_at;
    }
  }
  EXPECT_EQ(h.sink().lastCycle().command, all(idle));
  for (std::size_t m = 0; m < 4; ++m) {
    EXPECT_TRUE(h.esc(m).spinning()) << "motor " << m + 1;
    EXPECT_EQ(h.esc(m).ignoredCommands(), 0U);
    EXPECT_EQ(h.esc(m).command(), idle);
  }
}

TEST_F(LoopCoreTest, ArmAcceptedWhenHealthy) {
  h.steps(5);
  h.send(CommandKind::kArm, 3);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
  EXPECT_TRUE(h.sink().events(EventKind::kCommandRefused).empty());
}

TEST_F(LoopCoreTest, NumbersEveryEventItPublishesFromZeroWithoutAGap) {
  // Events from every stage: the ESC monitor (fresh), the vehicle (arm, command replies), the
  // setpoint stream (started, timeout) and the shutdown.
  h.steps(50);
  h.send(CommandKind::kArm, 3);
  h.step();
  h.sendSetpoint(0.4F, 4);
  h.steps(400);
  h.core().shutdown();
  const std::vector<EventRecord> events = h.sink().events();
  ASSERT_GE(events.size(), 8U);
  for (std::size_t i = 0; i < events.size(); ++i) {
    EXPECT_EQ(events[i].seq, i) << toString(events[i].kind);
  }
}

TEST_F(LoopCoreTest, ArmRefusedWhileAnEscHasNeverReported) {
  h.esc(2).setSilent(true);
  h.steps(50);
  h.send(CommandKind::kArm, 11);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  const auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kEscStale);
  EXPECT_EQ(refused[0].request_id, 11U);
  EXPECT_EQ(refused[0].motor, 3U);
  EXPECT_EQ(refused[0].value, 0b0100U);
  EXPECT_EQ(h.sink().lastCycle().esc_stale_mask, 0b0100U);
  // Never heard is not an event; each ESC heard is.
  EXPECT_TRUE(h.sink().events(EventKind::kEscStale).empty());
  EXPECT_EQ(h.sink().events(EventKind::kEscFresh).size(), 3U);
}

TEST_F(LoopCoreTest, ArmRefusedAfterAnEscWentStale) {
  h.steps(50);
  h.esc(0).setSilent(true);
  h.steps(200);
  const auto stale = h.sink().events(EventKind::kEscStale);
  ASSERT_EQ(stale.size(), 1U);
  EXPECT_EQ(stale[0].motor, 1U);
  h.send(CommandKind::kArm, 12);
  h.step();
  const auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kEscStale);
  EXPECT_EQ(refused[0].motor, 1U);
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);

  // It comes back: fresh again, and arming works.
  h.esc(0).setSilent(false);
  h.steps(50);
  EXPECT_EQ(h.sink().events(EventKind::kEscFresh).size(), 5U);  // 4 at start, 1 now
  h.send(CommandKind::kArm, 13);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
}

TEST_F(LoopCoreTest, ArmRefusedWhileForeignMasterSeenInTheLast500Ms) {
  h.steps(10);
  // A foreign master talks for 300 ms, one RawCommand every 10 ms: one episode, one event.
  std::int64_t last_foreign_ns = 0;
  for (int i = 0; i < 30; ++i) {
    h.bus().setTime(now());
    h.foreign().sendRawCommand();
    last_foreign_ns = now();
    h.steps(10);
  }
  const auto foreign = h.sink().events(EventKind::kForeignMaster);
  ASSERT_EQ(foreign.size(), 1U);
  EXPECT_EQ(foreign[0].reason, Reason::kForeignMaster);

  h.send(CommandKind::kArm, 21);
  h.step();
  auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kForeignMaster);
  EXPECT_EQ(refused[0].request_id, 21U);

  // Still refused at exactly 500 ms after the last one...
  while (now() < last_foreign_ns + 500 * kMs) {
    h.step();
  }
  h.send(CommandKind::kArm, 22);
  h.step();
  refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 2U);
  EXPECT_EQ(refused[1].reason, Reason::kForeignMaster);
  // ... and accepted once 500 ms have passed.
  h.send(CommandKind::kArm, 23);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);

  // A new episode is reported again.
  h.bus().setTime(now());
  h.foreign().sendRawCommand();
  h.steps(2);
  EXPECT_EQ(h.sink().events(EventKind::kForeignMaster).size(), 2U);
}

TEST_F(LoopCoreTest, EscErrorsAreReportedAndBlockArmingForASecondAfterTheLastRise) {
  h.steps(100);  // every ESC has reported
  h.esc(1).addErrors(3);
  h.steps(50);  // the next esc.Status (25 Hz) carries them
  auto errors = h.sink().events(EventKind::kEscErrors);
  ASSERT_EQ(errors.size(), 1U);
  EXPECT_EQ(errors[0].motor, 2U);
  EXPECT_EQ(errors[0].value, 3U);
  const std::int64_t rose_at = errors[0].time_ns;
  EXPECT_EQ(h.sink().cycles().back().esc_error_mask, 0x02);

  h.send(CommandKind::kArm, 31);
  h.step();
  const auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kEscErrors);
  EXPECT_EQ(refused[0].motor, 2U);
  EXPECT_EQ(refused[0].value, 0x02U);

  // The same count again in later statuses is not new: a second after the rise, arming is allowed.
  while (now() <= rose_at + kS) {
    h.step();
  }
  h.step();  // the cycle that starts past the hold-off
  EXPECT_EQ(h.sink().cycles().back().esc_error_mask, 0);
  EXPECT_EQ(h.sink().events(EventKind::kEscErrors).size(), 1U);
  armAndSettle(32);
}

TEST_F(LoopCoreTest, EscErrorsInFlightAreReportedAtMostOnceASecondAndTheVehicleFliesOn) {
  h.steps(100);
  armAndSettle();
  const std::int64_t first_at = now();
  // A count that keeps rising, every status for 1.5 s: two events (one a second), no failsafe.
  while (now() < first_at + 1'500 * kMs) {
    h.esc(0).addErrors(1);
    h.steps(40);
  }
  const auto errors = h.sink().events(EventKind::kEscErrors);
  ASSERT_EQ(errors.size(), 2U);
  EXPECT_EQ(errors[0].motor, 1U);
  EXPECT_GE(errors[1].time_ns - errors[0].time_ns, kS);
  EXPECT_GT(errors[1].value, errors[0].value);
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
  EXPECT_TRUE(h.esc(0).spinning()) << "an ESC reporting errors still spins: cutting it would crash";

  // A reboot clears AM32's count: the lower count is no rise (the reboot has its own event).
  h.steps(2'000);  // uptime past 1 s, so the reboot shows
  h.esc(0).reboot(now());
  h.steps(100);
  EXPECT_EQ(h.sink().events(EventKind::kEscErrors).size(), 2U);
  EXPECT_EQ(h.sink().events(EventKind::kEscRebooted).size(), 1U);
}

TEST_F(LoopCoreTest, DisarmStopsTheMotorsAndAnnouncesAtOnce) {
  h.steps(5);
  armAndSettle();
  const std::int64_t disarmed_at = now();
  h.send(CommandKind::kDisarm, 31);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  const auto changed = h.sink().events(EventKind::kStateChanged);
  ASSERT_EQ(changed.size(), 2U);
  EXPECT_EQ(changed[1].from, VehicleState::kArmed);
  EXPECT_EQ(changed[1].to, VehicleState::kDisarmed);
  EXPECT_EQ(changed[1].reason, Reason::kOperator);
  EXPECT_EQ(changed[1].request_id, 31U);
  EXPECT_EQ(perMotor(h, rawCommands(h).back().raw), kZeros);
  EXPECT_EQ(armingStatuses(h).back().time_ns, disarmed_at);
  EXPECT_EQ(armingStatuses(h).back().arming, dronecan::ArmingStatus::kStatusDisarmed);

  // Disarm while disarmed: refused, nothing changes.
  h.send(CommandKind::kDisarm, 32);
  h.step();
  const auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kNotArmed);
  EXPECT_EQ(refused[0].request_id, 32U);
}

TEST_F(LoopCoreTest, KillStopsAtOnceAndArmIsRefusedUntilDisarm) {
  h.steps(5);
  armAndSettle();
  const std::int64_t killed_at = now();
  h.send(CommandKind::kKill, 41);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kKilled);
  // In the same cycle: a zero RawCommand, then ArmingStatus disarmed.
  const std::vector<Sent> sent = sentByDaemon(h);
  std::vector<Sent> at_kill;
  std::copy_if(sent.begin(), sent.end(), std::back_inserter(at_kill),
               [&](const Sent& s) { return s.time_ns == killed_at; });
  ASSERT_GE(at_kill.size(), 2U);
  EXPECT_EQ(at_kill[0].type, dronecan::RawCommand::kDataTypeId);
  EXPECT_EQ(perMotor(h, at_kill[0].raw), kZeros);
  EXPECT_EQ(at_kill[1].type, dronecan::ArmingStatus::kDataTypeId);
  EXPECT_EQ(at_kill[1].arming, dronecan::ArmingStatus::kStatusDisarmed);

  h.send(CommandKind::kArm, 42);
  h.steps(100);
  EXPECT_EQ(h.core().state(), VehicleState::kKilled);
  auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kKilled);
  EXPECT_EQ(refused[0].request_id, 42U);
  for (const Sent& s : rawCommands(h)) {
    if (s.time_ns >= killed_at) {
      ASSERT_EQ(perMotor(h, s.raw), kZeros);
    }
  }

  // Kill again: accepted, nothing changes.
  h.send(CommandKind::kKill, 43);
  h.step();
  EXPECT_EQ(h.sink().events(EventKind::kCommandAccepted).back().request_id, 43U);

  h.send(CommandKind::kDisarm, 44);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  const auto changed = h.sink().events(EventKind::kStateChanged);
  EXPECT_EQ(changed.back().from, VehicleState::kKilled);
  EXPECT_EQ(changed.back().to, VehicleState::kDisarmed);
  h.send(CommandKind::kArm, 45);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
}

TEST_F(LoopCoreTest, HoldsLevelHoverWithoutASetpointStream) {
  armAndSettle();
  h.steps(2'000);  // far beyond the setpoint timeout: no stream, so no timeout
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
  const CycleRecord cycle = h.sink().lastCycle();
  EXPECT_FALSE(cycle.setpoint_from_stream);
  EXPECT_EQ(cycle.setpoint_attitude_wxyz, (std::array<float, 4>{1.0F, 0.0F, 0.0F, 0.0F}));
  const auto& airframe = h.config().airframe;
  const double hover = airframe.mass_kg * 9.80665 / (4.0 * airframe.max_thrust_per_motor_n);
  EXPECT_NEAR(cycle.setpoint_collective_thrust, hover, 1e-6);
  EXPECT_TRUE(h.sink().events(EventKind::kSetpointTimeout).empty());
}

TEST_F(LoopCoreTest, SetpointStreamTimeoutWhileArmedGivesFailsafe) {
  armAndSettle();
  // 50 Hz for one second.
  std::int64_t last_sample_ns = 0;
  for (int i = 0; i < 50; ++i) {
    h.sendSetpoint(0.4F, static_cast<std::uint32_t>(100 + i));
    last_sample_ns = now();
    h.steps(20);
  }
  const auto started = h.sink().events(EventKind::kSetpointStreamStarted);
  ASSERT_EQ(started.size(), 1U);
  EXPECT_EQ(started[0].request_id, 100U);
  EXPECT_TRUE(h.sink().lastCycle().setpoint_from_stream);
  EXPECT_FLOAT_EQ(h.sink().lastCycle().setpoint_collective_thrust, 0.4F);
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);

  // The stream stops: ARMED while the gap is at most 200 ms, FAILSAFE in the first cycle past.
  const std::int64_t timeout_ns = 200 * kMs;
  while (now() <= last_sample_ns + timeout_ns) {
    h.step();
    ASSERT_EQ(h.core().state(), VehicleState::kArmed);
  }
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kFailsafe);
  const auto timeout = h.sink().events(EventKind::kSetpointTimeout);
  ASSERT_EQ(timeout.size(), 1U);
  EXPECT_EQ(timeout[0].time_ns, last_sample_ns + timeout_ns + kMs);
  const auto changed = h.sink().events(EventKind::kStateChanged);
  EXPECT_EQ(changed.back().from, VehicleState::kArmed);
  EXPECT_EQ(changed.back().to, VehicleState::kFailsafe);
  EXPECT_EQ(changed.back().reason, Reason::kSetpointTimeout);

  // FAILSAFE after flying holds level at 0.9 of the hover thrust (a slow descent: there is no
  // altitude sensor), and says WARNING in its heartbeat. Level and still, the four motors share
  // it equally: command = sqrt(0.9 m g / 4 / T_max) of full scale at the nominal voltage.
  h.steps(1'500);
  const auto command = h.sink().lastCycle().command;
  const double descent = std::sqrt(0.9 * h.config().airframe.mass_kg * 9.80665 / 4.0 /
                                   h.config().airframe.max_thrust_per_motor_n) *
                         8191.0;
  for (std::size_t motor = 0; motor < 4; ++motor) {
    EXPECT_NEAR(command[motor], descent, 30.0) << "motor " << motor + 1;
    EXPECT_EQ(command[motor], command[0]);
  }
  EXPECT_FALSE(h.sink().lastCycle().setpoint_from_stream);
  EXPECT_EQ(nodeStatuses(h).back().node.health, dronecan::NodeStatus::Health::kWarning);
  EXPECT_EQ(armingStatuses(h).back().arming, dronecan::ArmingStatus::kStatusFullyArmed);

  // A new stream does not leave FAILSAFE; arm is refused; disarm is the way out.
  h.sendSetpoint(0.4F);
  h.send(CommandKind::kArm, 200);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kFailsafe);
  EXPECT_EQ(h.sink().events(EventKind::kCommandRefused).back().reason, Reason::kAlreadyArmed);
  h.send(CommandKind::kDisarm, 201);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
}

TEST_F(LoopCoreTest, SetpointStreamTimeoutWhileDisarmedIsOnlyAnEvent) {
  h.sendSetpoint(0.3F);
  h.steps(300);
  EXPECT_EQ(h.sink().events(EventKind::kSetpointTimeout).size(), 1U);
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  EXPECT_FALSE(h.sink().lastCycle().setpoint_from_stream);
}

TEST_F(LoopCoreTest, InvalidSetpointsAreRefused) {
  const float nan = std::nanf("");
  const std::array<Command, 4> invalid{{
      {.kind = CommandKind::kSetpoint, .request_id = 61, .collective_thrust = 1.5F},
      {.kind = CommandKind::kSetpoint, .request_id = 62, .collective_thrust = nan},
      {.kind = CommandKind::kSetpoint,
       .request_id = 63,
       .attitude_wxyz = {0.0F, 0.0F, 0.0F, 0.0F},
       .collective_thrust = 0.5F},
      {.kind = CommandKind::kSetpoint,
       .request_id = 64,
       .attitude_wxyz = {1.0F, nan, 0.0F, 0.0F},
       .collective_thrust = 0.5F},
  }};
  for (const Command& command : invalid) {
    ASSERT_TRUE(h.push(command));
  }
  h.step();
  const auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 4U);
  for (std::size_t i = 0; i < refused.size(); ++i) {
    EXPECT_EQ(refused[i].reason, Reason::kInvalidSetpoint);
    EXPECT_EQ(refused[i].request_id, 61U + i);
  }
  EXPECT_FALSE(h.sink().lastCycle().setpoint_from_stream);
  EXPECT_TRUE(h.sink().events(EventKind::kSetpointStreamStarted).empty());

  // A quaternion a little off unit length is accepted and normalised.
  ASSERT_TRUE(h.push({.kind = CommandKind::kSetpoint,
                      .request_id = 65,
                      .attitude_wxyz = {0.0F, 0.0F, 0.0F, 1.001F},
                      .collective_thrust = 0.5F}));
  h.step();
  EXPECT_TRUE(h.sink().lastCycle().setpoint_from_stream);
  EXPECT_FLOAT_EQ(h.sink().lastCycle().setpoint_attitude_wxyz[3], 1.0F);
}

TEST_F(LoopCoreTest, StaleEscWhileArmedGivesFailsafe) {
  armAndSettle();
  h.steps(100);
  h.esc(1).setSilent(true);
  h.steps(200);
  EXPECT_EQ(h.core().state(), VehicleState::kFailsafe);
  const auto stale = h.sink().events(EventKind::kEscStale);
  ASSERT_EQ(stale.size(), 1U);
  EXPECT_EQ(stale[0].motor, 2U);
  const auto changed = h.sink().events(EventKind::kStateChanged);
  EXPECT_EQ(changed.back().to, VehicleState::kFailsafe);
  EXPECT_EQ(changed.back().reason, Reason::kEscStale);
  EXPECT_EQ(changed.back().motor, 2U);
  EXPECT_EQ(changed.back().time_ns, stale[0].time_ns);
  // The documented choice: FAILSAFE keeps every motor at idle.
  EXPECT_EQ(h.sink().lastCycle().command, all(idleOf(h.config())));
  EXPECT_EQ(h.sink().lastCycle().esc_stale_mask, 0b0010U);

  h.esc(1).setSilent(false);
  h.steps(100);
  EXPECT_EQ(h.core().state(), VehicleState::kFailsafe);  // latched until disarm
  EXPECT_EQ(h.sink().lastCycle().esc_stale_mask, 0U);
}

TEST_F(LoopCoreTest, EscRebootWhileArmedGetsAZeroCommandBeforeItSpinsAgain) {
  h.steps(3'000);  // ESC uptime 2 s, so that a reboot shows as uptime going backwards
  armAndSettle();
  h.steps(100);
  ASSERT_TRUE(h.esc(3).spinning());

  const std::int64_t rebooted_at = now();
  h.esc(3).reboot(rebooted_at);
  h.steps(20);

  const auto rebooted = h.sink().events(EventKind::kEscRebooted);
  ASSERT_EQ(rebooted.size(), 1U);
  EXPECT_EQ(rebooted[0].motor, 4U);
  EXPECT_EQ(rebooted[0].time_ns, rebooted_at);
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);

  const std::int16_t idle = idleOf(h.config());
  std::size_t zeros_to_motor4 = 0;
  for (const Sent& s : rawCommands(h)) {
    if (s.time_ns < rebooted_at) {
      continue;
    }
    const auto per_motor = perMotor(h, s.raw);
    EXPECT_EQ(per_motor[0], idle);
    EXPECT_EQ(per_motor[1], idle);
    EXPECT_EQ(per_motor[2], idle);
    if (s.time_ns < rebooted_at + 2 * kMs) {
      EXPECT_EQ(per_motor[3], 0) << s.time_ns - rebooted_at;
      ++zeros_to_motor4;
    } else {
      EXPECT_EQ(per_motor[3], idle) << s.time_ns - rebooted_at;
    }
  }
  EXPECT_GE(zeros_to_motor4, 1U);
  // ArmingStatus 255 again at once: the rebooted ESC forgot it.
  EXPECT_EQ(armingStatuses(h).back().time_ns, rebooted_at);
  EXPECT_EQ(armingStatuses(h).back().arming, dronecan::ArmingStatus::kStatusFullyArmed);
  // The AM32-like ESC saw 255 then a zero, so it spins again without ignoring a command.
  EXPECT_TRUE(h.esc(3).spinning());
  EXPECT_EQ(h.esc(3).ignoredCommands(), 0U);
}

TEST_F(LoopCoreTest, ShutdownSendsZeroThenArmingStatusDisarmedLast) {
  armAndSettle();
  h.steps(100);
  h.bus().setTime(now());
  h.core().shutdown();

  const std::vector<Sent> sent = sentByDaemon(h);
  ASSERT_GE(sent.size(), 2U);
  const Sent& last_raw = sent[sent.size() - 2];
  const Sent& last = sent.back();
  EXPECT_EQ(last_raw.type, dronecan::RawCommand::kDataTypeId);
  EXPECT_EQ(perMotor(h, last_raw.raw), kZeros);
  EXPECT_EQ(last.type, dronecan::ArmingStatus::kDataTypeId);
  EXPECT_EQ(last.arming, dronecan::ArmingStatus::kStatusDisarmed);

  const auto changed = h.sink().events(EventKind::kStateChanged);
  EXPECT_EQ(changed.back().from, VehicleState::kArmed);
  EXPECT_EQ(changed.back().to, VehicleState::kDisarmed);
  EXPECT_EQ(changed.back().reason, Reason::kShutdown);
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);

  // After shutdown nothing arms it again, and a step still sends zeros.
  h.send(CommandKind::kArm, 51);
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  EXPECT_EQ(h.sink().events(EventKind::kCommandRefused).back().reason, Reason::kShutdown);
  EXPECT_EQ(perMotor(h, rawCommands(h).back().raw), kZeros);
}

TEST_F(LoopCoreTest, ShutdownWhileDisarmedStillSendsZeroAndDisarmed) {
  h.steps(10);
  h.core().shutdown();
  const std::vector<Sent> sent = sentByDaemon(h);
  ASSERT_GE(sent.size(), 2U);
  EXPECT_EQ(sent[sent.size() - 2].type, dronecan::RawCommand::kDataTypeId);
  EXPECT_EQ(sent.back().type, dronecan::ArmingStatus::kDataTypeId);
  EXPECT_EQ(sent.back().arming, dronecan::ArmingStatus::kStatusDisarmed);
  EXPECT_TRUE(h.sink().events(EventKind::kStateChanged).empty());
}

TEST_F(LoopCoreTest, CycleRecordsCarryTheShellCountersAndMissedPeriodsGiveAnEvent) {
  h.core().setShellCounters(3, 2);
  h.step();
  EXPECT_EQ(h.sink().lastCycle().late_wakeups, 3U);
  EXPECT_EQ(h.sink().lastCycle().missed_periods, 2U);
  auto overruns = h.sink().events(EventKind::kOverrun);
  ASSERT_EQ(overruns.size(), 1U);
  EXPECT_EQ(overruns[0].value, 2U);
  h.core().setShellCounters(4, 2);  // a late wakeup alone is no event
  h.step();
  EXPECT_EQ(h.sink().events(EventKind::kOverrun).size(), 1U);
  // More missed periods within a second of the last event wait for the next
  // second, then come as one event carrying them all: no journal flood.
  h.core().setShellCounters(4, 5);
  h.step();
  h.core().setShellCounters(4, 7);
  h.step();
  EXPECT_EQ(h.sink().events(EventKind::kOverrun).size(), 1U);
  h.steps(1000);
  overruns = h.sink().events(EventKind::kOverrun);
  ASSERT_EQ(overruns.size(), 2U);
  EXPECT_EQ(overruns[1].value, 5U);
}

TEST_F(LoopCoreTest, CycleRecordsCarryTheEscRpm) {
  armAndSettle();
  h.steps(100);
  const CycleRecord cycle = h.sink().lastCycle();
  for (std::size_t m = 0; m < 4; ++m) {
    EXPECT_EQ(cycle.esc_rpm[m], 1000 + idleOf(h.config()));
  }
}

TEST_F(LoopCoreTest, AtMostSixteenCommandsPerCycleTheRestWait) {
  for (int i = 0; i < 20; ++i) {
    h.send(CommandKind::kDisarm, static_cast<std::uint32_t>(i));
  }
  h.step();
  EXPECT_EQ(h.sink().events(EventKind::kCommandRefused).size(), LoopCore::kMaxCommandsPerCycle);
  h.step();
  EXPECT_EQ(h.sink().events(EventKind::kCommandRefused).size(), 20U);
}

}  // namespace
}  // namespace qrecover::daemon::test
