// The loop core as one node among others on its ESC bus: a second master beside a running one,
// spoofed NodeStatus frames, a flood of spoofed start frames. The bench's harness is the running
// master and its four FakeEscs; a second LoopCore (its own EscLink, IMU, ring and sink) joins the
// same in-process bus with its own node id.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "can/dronecan/FrameId.hpp"
#include "can/dronecan/MessageCodec.hpp"
#include "can/dronecan/TailByte.hpp"
#include "daemon/core/LoopCore.hpp"
#include "tests/core/CollectingSink.hpp"
#include "tests/core/LoopHarness.hpp"

namespace qrecover::daemon::test {
namespace {

using Harness = LoopHarness<CollectingSink>;

constexpr std::uint8_t kSecondNodeId = 11;

/// Another qrecoverd on the same bus: the production loop core with its production settings.
class SecondCore {
 public:
  explicit SecondCore(Harness& h, std::uint8_t node_id = kSecondNodeId)
      : config_(configWithNodeId(h.config(), node_id)),
        link_(h.bus().addPort(), can::escLinkConfigFrom(config_)),
        imu_(config_),
        core_(loopCoreConfigFrom(config_), h.clock(), imu_, link_, commands_, sink_) {}

  void step() noexcept { core_.step(); }
  bool send(CommandKind kind, std::uint32_t request_id) noexcept {
    return commands_.tryPush(Command{.kind = kind, .request_id = request_id});
  }
  [[nodiscard]] std::uint8_t nodeId() const noexcept {
    return static_cast<std::uint8_t>(config_.can.node_id);
  }
  LoopCore& core() noexcept { return core_; }
  CollectingSink& sink() noexcept { return sink_; }

 private:
  static config::Config configWithNodeId(config::Config config, std::uint8_t node_id) {
    config.can.node_id = node_id;
    return config;
  }

  config::Config config_;
  can::EscLink link_;
  ReadyImu imu_;
  rt::SpscRing<Command> commands_{64};
  CollectingSink sink_;
  LoopCore core_;
};

/// Frames on the bus whose source is `node_id`.
std::size_t framesFrom(Harness& h, std::uint8_t node_id) {
  std::size_t count = 0;
  for (const can::CanFrame& frame : h.bus().recorded()) {
    const auto id = dronecan::parseMessageFrameId(frame.id);
    count += id && id->source_node_id == node_id ? 1U : 0U;
  }
  return count;
}

/// One single-frame message from `node_id`, stamped with the bus's time.
template <class Message>
void inject(can::CanTransport& port, const Message& message, std::uint8_t node_id,
            std::uint8_t transfer_id, std::uint8_t priority = 24) {
  std::array<can::CanFrame, dronecan::kMaxFramesOf<Message>> frames{};
  const std::size_t count = dronecan::encodeFrames(message, priority, node_id, transfer_id, frames);
  ASSERT_GE(count, 1U);
  for (std::size_t i = 0; i < count; ++i) {
    ASSERT_EQ(port.send(frames[i]), can::SendResult::kSent);
  }
}

std::vector<CycleRecord> cyclesFrom(const CollectingSink& sink, std::int64_t from_ns) {
  std::vector<CycleRecord> out;
  for (const CycleRecord& c : sink.cycles()) {
    if (c.time_ns >= from_ns) {
      out.push_back(c);
    }
  }
  return out;
}

TEST(LoopBus, ASecondInstanceBesideARunningMasterSendsNoFrameAndRefusesToArm) {
  Harness h;
  h.bus().record(true);
  h.steps(2'000);  // the first master runs: RawCommand every cycle, its broadcasts
  h.send(CommandKind::kArm, 1);
  h.steps(10);
  ASSERT_EQ(h.core().state(), VehicleState::kArmed);

  SecondCore second(h);
  for (int i = 0; i < 3'000; ++i) {
    h.bus().setTime(h.clock().nowNs());
    second.step();
    if (i == 1'500) {
      second.send(CommandKind::kArm, 7);
    }
    h.step();
  }
  // Not one frame from the second instance: no RawCommand over the first master's ESCs, no
  // ArmingStatus DISARMED, no NodeStatus.
  EXPECT_EQ(framesFrom(h, second.nodeId()), 0U);
  const auto foreign = second.sink().events(EventKind::kForeignMaster);
  ASSERT_EQ(foreign.size(), 1U);
  const auto refused = second.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kForeignMaster);
  EXPECT_EQ(second.core().state(), VehicleState::kDisarmed);
  // The first master flew on, undisturbed.
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
  for (std::size_t motor = 0; motor < 4; ++motor) {
    EXPECT_TRUE(h.esc(motor).spinning()) << motor;
  }
}

TEST(LoopBus, AForeignMasterThatSendsOnlyArmingStatusKeepsItSilent) {
  Harness h;  // its own core never steps: the bus holds the ESCs and another master only
  h.bus().record(true);
  can::CanTransport& other = h.bus().addPort();
  SecondCore core(h);
  std::uint8_t transfer_id = 0;
  for (int i = 0; i < 3'000; ++i) {
    const std::int64_t now = h.clock().nowNs();
    h.bus().setTime(now);
    if (i % 500 == 0) {  // a disarmed master's ArmingStatus at 2 Hz, no RawCommand
      inject(other, dronecan::ArmingStatus{.status = dronecan::ArmingStatus::kStatusDisarmed},
             ForeignMaster::kNodeId, transfer_id, 16);
      transfer_id = dronecan::nextTransferId(transfer_id);
    }
    for (std::size_t motor = 0; motor < 4; ++motor) {
      h.esc(motor).step(now);
    }
    core.step();
    h.clock().advance(Harness::kPeriodNs);
  }
  EXPECT_EQ(framesFrom(h, core.nodeId()), 0U);
  EXPECT_FALSE(core.sink().events(EventKind::kForeignMaster).empty());
}

TEST(LoopBus, ASpoofedNodeStatusWithAFallingUptimeDoesNotZeroTheMotor) {
  Harness h;
  h.bus().record(true);
  can::CanTransport& spoofer = h.bus().addPort();
  h.steps(3'000);  // ESC uptime 2 s
  h.send(CommandKind::kArm, 1);
  h.steps(100);
  ASSERT_TRUE(h.esc(3).spinning());

  // Motor 4's node id, uptime 0, ten times a second for two seconds: each alone is no reboot.
  const auto node_id = static_cast<std::uint8_t>(h.config().esc.node_ids[3]);
  const std::int64_t spoofed_from = h.clock().nowNs();
  for (int i = 0; i < 2'000; ++i) {
    if (i % 100 == 0) {
      h.bus().setTime(h.clock().nowNs());
      inject(spoofer, dronecan::NodeStatus{.uptime_sec = 0}, node_id,
             static_cast<std::uint8_t>(i / 100 % 32));
    }
    h.step();
  }
  EXPECT_TRUE(h.sink().events(EventKind::kEscRebooted).empty());
  for (const CycleRecord& c : cyclesFrom(h.sink(), spoofed_from)) {
    ASSERT_NE(c.command[3], 0) << "cycle " << c.cycle << ": motor 4 zeroed";
  }
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
  EXPECT_TRUE(h.esc(3).spinning());
}

TEST(LoopBus, ListensBeforeItTalksThenTalksOnAQuietBus) {
  Harness h(benchConfig(), /*listen_first=*/true);
  h.bus().record(true);
  const std::uint8_t own = static_cast<std::uint8_t>(h.config().can.node_id);
  h.steps(500);
  h.send(CommandKind::kArm, 1);  // ready IMU, fresh ESCs: only the listening stands in the way
  h.steps(600);                  // up to 1.099 s after its start
  EXPECT_EQ(framesFrom(h, own), 0U);
  EXPECT_EQ(h.core().silentCycles(), 1'100U);
  const auto refused = h.sink().events(EventKind::kCommandRefused);
  ASSERT_EQ(refused.size(), 1U);
  EXPECT_EQ(refused[0].reason, Reason::kBusListening);
  EXPECT_TRUE(h.sink().lastCycle().bus_listening);

  // 1.1 s of a quiet bus: RawCommand from now on every cycle, both broadcasts at once.
  h.step();
  EXPECT_FALSE(h.sink().lastCycle().bus_listening);
  EXPECT_EQ(framesFrom(h, own), 3U);  // RawCommand, ArmingStatus, NodeStatus
  h.steps(99);
  EXPECT_EQ(framesFrom(h, own), 102U);
  EXPECT_EQ(h.link().counters().raw_commands_sent, 100U);
  h.send(CommandKind::kArm, 2);
  h.steps(10);
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
}

TEST(LoopBus, ADisarmedMasterThatHearsAnotherFallsSilentUntilTheBusIsQuietAgain) {
  Harness h(benchConfig(), /*listen_first=*/true);
  h.bus().record(true);
  const std::uint8_t own = static_cast<std::uint8_t>(h.config().can.node_id);
  h.steps(2'000);
  ASSERT_FALSE(h.sink().lastCycle().bus_listening);
  // Another master for 200 ms, then gone.
  for (int i = 0; i < 20; ++i) {
    h.bus().setTime(h.clock().nowNs());
    h.foreign().sendRawCommand();
    h.steps(10);
  }
  const std::int64_t last_foreign_ns = h.clock().nowNs() - 10 * kMs;
  const std::size_t frames_then = framesFrom(h, own);
  h.steps(1'090);  // up to 1.099 s after its last RawCommand: still silent
  EXPECT_EQ(framesFrom(h, own), frames_then);
  EXPECT_TRUE(h.sink().lastCycle().bus_listening);
  EXPECT_EQ(h.sink().events(EventKind::kForeignMaster).size(), 1U);
  h.step();
  EXPECT_EQ(h.clock().nowNs() - kMs, last_foreign_ns + 1'100 * kMs);
  EXPECT_FALSE(h.sink().lastCycle().bus_listening);
  EXPECT_GT(framesFrom(h, own), frames_then);
}

TEST(LoopBus, AnArmedMasterKeepsCommandingWhenAnotherAppearsAndAnnouncesItsDisarm) {
  Harness h(benchConfig(), /*listen_first=*/true);
  h.bus().record(true);
  h.steps(1'200);
  h.send(CommandKind::kArm, 1);
  h.steps(100);
  ASSERT_EQ(h.core().state(), VehicleState::kArmed);
  const std::uint64_t sent_before = h.link().counters().raw_commands_sent;
  for (int i = 0; i < 50; ++i) {  // two masters fight: logged, the armed one flies on
    h.bus().setTime(h.clock().nowNs());
    h.foreign().sendRawCommand();
    h.step();
  }
  EXPECT_EQ(h.link().counters().raw_commands_sent, sent_before + 50U);
  EXPECT_EQ(h.sink().events(EventKind::kForeignMaster).size(), 1U);
  // Disarmed with the other master still there: its ESCs hear the zero and DISARMED once, then
  // it is silent.
  const std::uint64_t arming_before = h.link().counters().arming_sent;
  h.send(CommandKind::kDisarm, 2);
  h.bus().setTime(h.clock().nowNs());
  h.foreign().sendRawCommand();
  h.step();
  EXPECT_EQ(h.core().state(), VehicleState::kDisarmed);
  EXPECT_EQ(h.link().counters().raw_commands_sent, sent_before + 51U);
  EXPECT_EQ(h.link().counters().arming_sent, arming_before + 1U);
  EXPECT_EQ(h.sink().lastCycle().command, (std::array<std::int16_t, 4>{}));
  h.steps(100);
  EXPECT_EQ(h.link().counters().raw_commands_sent, sent_before + 51U);
  EXPECT_TRUE(h.sink().lastCycle().bus_listening);
}

TEST(LoopBus, ShutdownOfACoreThatNeverTalkedSendsNothing) {
  Harness h(benchConfig(), /*listen_first=*/true);
  h.bus().record(true);
  h.steps(100);
  h.core().shutdown();
  EXPECT_EQ(framesFrom(h, static_cast<std::uint8_t>(h.config().can.node_id)), 0U);
}

/// The first frame of a multi-frame esc.Status transfer (start, not end, toggle 0): it takes a
/// reassembler session until its transfer completes or times out.
can::CanFrame escStatusStartFrame(std::uint8_t source_node_id, std::uint8_t transfer_id) {
  can::CanFrame frame;
  frame.id = *dronecan::composeMessageFrameId({.priority = 24,
                                               .data_type_id = dronecan::EscStatus::kDataTypeId,
                                               .source_node_id = source_node_id});
  frame.dlc = 8;
  frame.data = {0x12,
                0x34,
                1,
                2,
                3,
                4,
                5,
                dronecan::encodeTailByte({.start_of_transfer = true,
                                          .end_of_transfer = false,
                                          .toggle = false,
                                          .transfer_id = transfer_id})};
  return frame;
}

TEST(LoopBus, AFloodOfSpoofedStartFramesLeavesTheEscsFresh) {
  Harness h;
  can::CanTransport& spoofer = h.bus().addPort();
  h.steps(500);
  h.send(CommandKind::kArm, 1);
  h.steps(100);
  ASSERT_EQ(h.core().state(), VehicleState::kArmed);

  // 24 unknown source ids, each starting an esc.Status transfer every cycle that never ends:
  // 24 frames a cycle, well within the link's 64 a poll.
  const std::int64_t flood_from = h.clock().nowNs();
  for (int i = 0; i < 2'000; ++i) {
    h.bus().setTime(h.clock().nowNs());
    for (std::uint8_t source = 60; source < 84; ++source) {
      ASSERT_EQ(spoofer.send(escStatusStartFrame(source, static_cast<std::uint8_t>(i % 32))),
                can::SendResult::kSent);
    }
    h.step();
  }
  EXPECT_TRUE(h.sink().events(EventKind::kEscStale).empty());
  for (const CycleRecord& c : cyclesFrom(h.sink(), flood_from)) {
    ASSERT_EQ(c.esc_stale_mask, 0U) << "cycle " << c.cycle;
  }
  EXPECT_EQ(h.core().state(), VehicleState::kArmed);
  for (std::size_t motor = 0; motor < 4; ++motor) {
    EXPECT_GT(h.link().report(motor).status_count, 2'000U / 40U) << motor;
  }
}

}  // namespace
}  // namespace qrecover::daemon::test
