// The master side of the ESC protocol (can/esc/EscLink) against an in-process bus: the frames it
// puts on the bus, bit by bit, and what it makes of the frames the ESCs send.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "can/dronecan/MessageCodec.hpp"
#include "can/esc/EscLink.hpp"
#include "can/memory/MemoryCanBus.hpp"

namespace qrecover::can {
namespace {

constexpr std::int64_t kMs = 1'000'000;

std::vector<std::uint8_t> dataOf(const CanFrame& frame) {
  return {frame.data.begin(), frame.data.begin() + frame.dlc};
}

// Sends `message` from `node_id` as a DroneCAN node would.
template <typename T>
void sendFrom(CanTransport& port, const T& message, std::uint8_t node_id,
              std::uint8_t transfer_id = 0, std::uint8_t priority = 24) {
  std::array<CanFrame, dronecan::kMaxFramesOf<T>> frames{};
  const std::size_t count = dronecan::encodeFrames(message, priority, node_id, transfer_id, frames);
  ASSERT_GT(count, 0U);
  for (std::size_t i = 0; i < count; ++i) {
    ASSERT_EQ(port.send(frames[i]), SendResult::kSent);
  }
}

dronecan::EscStatus statusWith(std::int32_t rpm, std::uint8_t esc_index) {
  return dronecan::EscStatus{.error_count = 7,
                             .voltage_v = 16.0F,
                             .current_a = 2.5F,
                             .temperature_k = 300.0F,
                             .rpm = rpm,
                             .power_rating_pct = 40,
                             .esc_index = esc_index};
}

dronecan::NodeStatus heartbeat(std::uint32_t uptime_s) {
  return dronecan::NodeStatus{.uptime_sec = uptime_s};
}

class EscLinkTest : public ::testing::Test {
 protected:
  MemoryCanBus bus;
  MemoryCanBus::Port& master_port = bus.addPort();
  MemoryCanBus::Port& esc_port = bus.addPort();  // all four ESCs, and whoever else talks
};

// Motor 1..4 in slots 2, 0, 3, 1: RawCommand carries cmd = {m2, m4, m1, m3}. With
// m = {1000, -1000, 8191, -8192} the slots hold {-1000, -8192, 1000, 8191}; each int14 goes out
// as its low byte, then its top 6 bits:
//   -1000 = 0x3C18: 00011000 111100      -8192 = 0x2000: 00000000 100000
//    1000 = 0x03E8: 11101000 000011       8191 = 0x1FFF: 11111111 011111
// back to back: 00011000 11110000 00000010 00001110 10000000 11111111 11011111, then the tail.
TEST_F(EscLinkTest, RawCommandMapsMotorsToTheirSlotsInOneFrame) {
  EscLinkConfig config;
  config.esc_index = {2, 0, 3, 1};
  EscLink link(master_port, config);
  bus.record(true);
  ASSERT_EQ(link.sendRawCommand({1000, -1000, 8191, -8192}), SendResult::kSent);
  ASSERT_EQ(bus.recorded().size(), 1U);
  const CanFrame& frame = bus.recorded()[0];
  // priority 0 << 24 | type 1030 << 8 | message | source node 10
  EXPECT_EQ(frame.id, (0U << 24) | (1030U << 8) | 10U);
  EXPECT_EQ(dataOf(frame),
            (std::vector<std::uint8_t>{0x18, 0xF0, 0x02, 0x0E, 0x80, 0xFF, 0xDF, 0xC0}));
  EXPECT_EQ(link.counters().raw_commands_sent, 1U);
}

TEST_F(EscLinkTest, RawCommandUsesTheConfiguredPriorityAndNodeId) {
  EscLinkConfig config;
  config.own_node_id = 42;
  config.raw_command_priority = 7;
  EscLink link(master_port, config);
  bus.record(true);
  ASSERT_EQ(link.sendRawCommand({0, 0, 0, 0}), SendResult::kSent);
  ASSERT_EQ(bus.recorded().size(), 1U);
  EXPECT_EQ(bus.recorded()[0].id, (7U << 24) | (1030U << 8) | 42U);
  EXPECT_EQ(dataOf(bus.recorded()[0]), (std::vector<std::uint8_t>{0, 0, 0, 0, 0, 0, 0, 0xC0}));
}

TEST_F(EscLinkTest, ArmingStatusSays255OrZeroAtTheStatusPriority) {
  EscLink link(master_port, EscLinkConfig{});
  bus.record(true);
  ASSERT_EQ(link.sendArmingStatus(true), SendResult::kSent);
  ASSERT_EQ(link.sendArmingStatus(false), SendResult::kSent);
  ASSERT_EQ(bus.recorded().size(), 2U);
  EXPECT_EQ(bus.recorded()[0].id, (16U << 24) | (1100U << 8) | 10U);
  EXPECT_EQ(dataOf(bus.recorded()[0]), (std::vector<std::uint8_t>{0xFF, 0xC0}));
  EXPECT_EQ(dataOf(bus.recorded()[1]), (std::vector<std::uint8_t>{0x00, 0xC1}));
  EXPECT_EQ(link.counters().arming_sent, 2U);
}

// uptime 0x01020304 little-endian, then health 1 (bits 7..6), mode 2 (bits 5..3), sub_mode 0.
TEST_F(EscLinkTest, NodeStatusCarriesUptimeHealthAndMode) {
  EscLink link(master_port, EscLinkConfig{});
  bus.record(true);
  ASSERT_EQ(link.sendNodeStatus(0x01020304U, 1, 2), SendResult::kSent);
  ASSERT_EQ(bus.recorded().size(), 1U);
  EXPECT_EQ(bus.recorded()[0].id, (16U << 24) | (341U << 8) | 10U);
  EXPECT_EQ(dataOf(bus.recorded()[0]),
            (std::vector<std::uint8_t>{0x04, 0x03, 0x02, 0x01, 0b01'010'000, 0x00, 0x00, 0xC0}));
  EXPECT_EQ(link.counters().node_status_sent, 1U);
}

TEST_F(EscLinkTest, TransferIdsCountPerTypeAndWrapAfter31) {
  EscLink link(master_port, EscLinkConfig{});
  bus.record(true);
  for (int i = 0; i < 33; ++i) {
    ASSERT_EQ(link.sendRawCommand({0, 0, 0, 0}), SendResult::kSent);
  }
  ASSERT_EQ(link.sendArmingStatus(true), SendResult::kSent);
  ASSERT_EQ(link.sendNodeStatus(1, 0, 0), SendResult::kSent);
  ASSERT_EQ(link.sendRawCommand({0, 0, 0, 0}), SendResult::kSent);
  ASSERT_EQ(link.sendArmingStatus(true), SendResult::kSent);

  const std::vector<CanFrame>& frames = bus.recorded();
  ASSERT_EQ(frames.size(), 37U);
  auto tail = [](const CanFrame& frame) { return frame.data[frame.dlc - 1U]; };
  for (std::size_t i = 0; i < 33; ++i) {
    EXPECT_EQ(tail(frames[i]), 0xC0U | (i % 32U)) << "RawCommand " << i;
  }
  EXPECT_EQ(tail(frames[33]), 0xC0U);       // ArmingStatus: its own counter, from 0
  EXPECT_EQ(tail(frames[34]), 0xC0U);       // NodeStatus: its own counter, from 0
  EXPECT_EQ(tail(frames[35]), 0xC0U | 1U);  // RawCommand: 33rd transfer, after the wrap
  EXPECT_EQ(tail(frames[36]), 0xC0U | 1U);  // ArmingStatus: second transfer
}

TEST_F(EscLinkTest, StatusGoesToTheMotorOfItsNodeId) {
  EscLink link(master_port, EscLinkConfig{});  // motor 3 is node 22, slot 2
  bus.setTime(5 * kMs);
  sendFrom(esc_port, statusWith(12345, 2), 22);
  bus.setTime(6 * kMs);
  link.poll(6 * kMs);

  const EscReport& motor3 = link.report(2);
  EXPECT_TRUE(motor3.status_seen);
  EXPECT_EQ(motor3.status_time_ns, 5 * kMs);  // the first frame's receive time
  EXPECT_EQ(motor3.rpm, 12345);
  EXPECT_EQ(motor3.error_count, 7U);
  EXPECT_FLOAT_EQ(motor3.voltage_v, 16.0F);
  EXPECT_FLOAT_EQ(motor3.current_a, 2.5F);
  EXPECT_FLOAT_EQ(motor3.temperature_k, 300.0F);
  EXPECT_EQ(motor3.power_rating_pct, 40);
  EXPECT_EQ(motor3.esc_index, 2);
  EXPECT_EQ(motor3.status_count, 1U);
  for (const std::size_t other : {0U, 1U, 3U}) {
    EXPECT_FALSE(link.report(other).status_seen) << "motor " << other + 1;
  }
  EXPECT_EQ(link.counters().esc_index_mismatches, 0U);
  EXPECT_EQ(link.counters().rx.count(dronecan::RxOutcome::kTransferComplete), 1U);
}

// With esc_index permuted, the status is still found by node id; its esc_index is only checked.
TEST_F(EscLinkTest, StatusIsMappedByNodeIdNotByEscIndex) {
  EscLinkConfig config;
  config.esc_index = {3, 2, 1, 0};
  EscLink link(master_port, config);
  sendFrom(esc_port, statusWith(100, 3), 20);  // motor 1, slot 3: as configured
  sendFrom(esc_port, statusWith(200, 0), 21);  // motor 2 claims slot 0: miswired
  link.poll(1 * kMs);
  EXPECT_EQ(link.report(0).rpm, 100);
  EXPECT_EQ(link.report(1).rpm, 200);
  EXPECT_EQ(link.report(1).esc_index, 0);
  EXPECT_FALSE(link.report(3).status_seen);
  EXPECT_EQ(link.counters().esc_index_mismatches, 1U);
}

TEST_F(EscLinkTest, StatusFromAnUnknownNodeIsCountedNotStored) {
  EscLink link(master_port, EscLinkConfig{});
  sendFrom(esc_port, statusWith(999, 0), 50);
  link.poll(1 * kMs);
  EXPECT_EQ(link.counters().unknown_node_frames, 1U);
  for (std::size_t motor = 0; motor < kMotorCount; ++motor) {
    EXPECT_FALSE(link.report(motor).status_seen);
  }
}

TEST_F(EscLinkTest, AnEscIsStaleUntilItsFirstStatusAndAfterTheTimeout) {
  EscLinkConfig config;
  config.status_timeout_ns = 100 * kMs;
  EscLink link(master_port, config);
  EXPECT_TRUE(link.stale(0, 0));
  bus.setTime(1000 * kMs);
  sendFrom(esc_port, statusWith(1, 0), 20);
  link.poll(1000 * kMs);
  EXPECT_FALSE(link.stale(0, 1000 * kMs));
  EXPECT_FALSE(link.stale(0, 1100 * kMs));  // exactly the timeout old: still fresh
  EXPECT_TRUE(link.stale(0, 1100 * kMs + 1));
  EXPECT_TRUE(link.stale(1, 1000 * kMs));  // motor 2 never reported
  EXPECT_TRUE(link.stale(4, 1000 * kMs));  // no such motor

  bus.setTime(1150 * kMs);  // a new status makes it fresh again
  sendFrom(esc_port, statusWith(2, 0), 20, 1);
  link.poll(1150 * kMs);
  EXPECT_FALSE(link.stale(0, 1200 * kMs));
  EXPECT_EQ(link.report(0).rpm, 2);
}

// A stamp from the future (a clock mix-up in a transport) must not keep an ESC fresh.
TEST_F(EscLinkTest, AStampLaterThanNowCountsAsReceivedNow) {
  EscLink link(master_port, EscLinkConfig{});
  bus.setTime(10'000 * kMs);
  sendFrom(esc_port, statusWith(1, 0), 20);
  link.poll(500 * kMs);
  EXPECT_EQ(link.report(0).status_time_ns, 500 * kMs);
  EXPECT_TRUE(link.stale(0, 601 * kMs));
}

// Motor 4's ESC as an AM32 node: NodeStatus every second, esc.Status every 40 ms, transfer ids
// from 0 at every boot.
class Am32Node {
 public:
  Am32Node(MemoryCanBus& bus, CanTransport& port) : bus_(bus), port_(port) {}
  /// Runs the node from `from_ns` to `to_ns` (exclusive), polling `link` every millisecond.
  void run(EscLink& link, std::int64_t from_ns, std::int64_t to_ns) {
    for (std::int64_t t = from_ns; t < to_ns; t += kMs) {
      bus_.setTime(t);
      if ((t - boot_ns_) % (40 * kMs) == 0) {
        sendFrom(port_, statusWith(0, 3), 23, status_tid_);
        status_tid_ = dronecan::nextTransferId(status_tid_);
      }
      if ((t - boot_ns_) % (1000 * kMs) == 0) {
        sendFrom(port_, heartbeat(static_cast<std::uint32_t>((t - boot_ns_) / (1000 * kMs))), 23,
                 node_tid_);
        node_tid_ = dronecan::nextTransferId(node_tid_);
      }
      link.poll(t);
    }
  }
  void reboot(std::int64_t now_ns) {
    boot_ns_ = now_ns;
    status_tid_ = 0;
    node_tid_ = 0;
  }
  [[nodiscard]] std::uint8_t nextStatusTransferId() const { return status_tid_; }

 private:
  MemoryCanBus& bus_;
  CanTransport& port_;
  std::int64_t boot_ns_ = 0;
  std::uint8_t status_tid_ = 0;
  std::uint8_t node_tid_ = 0;
};

TEST_F(EscLinkTest, ARebootIsCountedWhenTheEscStatusStreamRestartsWithTheUptime) {
  EscLink link(master_port, EscLinkConfig{});
  Am32Node esc(bus, esc_port);
  esc.run(link, 0, 2'500 * kMs);
  ASSERT_EQ(link.report(3).uptime_s, 2U);
  ASSERT_NE(esc.nextStatusTransferId(), 0U);  // its first esc.Status after boot breaks the sequence
  esc.reboot(2'500 * kMs);
  esc.run(link, 2'500 * kMs, 2'501 * kMs);  // both at once after start-up, as AM32
  EXPECT_EQ(link.report(3).reboots, 1U);
  EXPECT_EQ(link.report(3).uptime_s, 0U);
  esc.run(link, 2'501 * kMs, 6'000 * kMs);  // and then it just counts on
  EXPECT_EQ(link.report(3).reboots, 1U);
  EXPECT_EQ(link.report(0).reboots, 0U);
}

TEST_F(EscLinkTest, ARebootWhoseFirstStatusLooksInSequenceIsCountedOneHeartbeatLater) {
  EscLink link(master_port, EscLinkConfig{});
  Am32Node esc(bus, esc_port);
  esc.run(link, 0, 1'280 * kMs);  // 32 esc.Status: the next transfer id is 0 anyway
  ASSERT_EQ(esc.nextStatusTransferId(), 0U);
  esc.reboot(1'280 * kMs);
  esc.run(link, 1'280 * kMs, 2'279 * kMs);
  EXPECT_EQ(link.report(3).reboots, 0U);    // uptime 0 alone is only a candidate
  esc.run(link, 2'279 * kMs, 2'281 * kMs);  // uptime 1, counting on from the boot
  EXPECT_EQ(link.report(3).reboots, 1U);
}

TEST_F(EscLinkTest, AFallingUptimeAloneIsNoReboot) {
  EscLink link(master_port, EscLinkConfig{});
  Am32Node esc(bus, esc_port);
  esc.run(link, 0, 3'000 * kMs);
  // A spoofed heartbeat with motor 4's node id, uptime 0, between the ESC's own: the ESC's next
  // heartbeat goes on with its count and drops the claim.
  for (std::int64_t t = 3'000 * kMs; t < 10'000 * kMs; t += 1'000 * kMs) {
    esc.run(link, t, t + 300 * kMs);
    sendFrom(esc_port, heartbeat(0), 23, 0);
    esc.run(link, t + 300 * kMs, t + 1'000 * kMs);
  }
  EXPECT_EQ(link.report(3).reboots, 0U);
  EXPECT_EQ(link.report(3).node_status_count, 17U);
  // An uptime that jumps forward (a spoofed huge one) does not move the count either, so the
  // ESC's own heartbeat afterwards is no fall.
  sendFrom(esc_port, heartbeat(1'000'000), 23, 0);
  esc.run(link, 10'000 * kMs, 13'000 * kMs);
  EXPECT_EQ(link.report(3).reboots, 0U);
}

TEST_F(EscLinkTest, UptimeGoingBackwardsAloneCountsNoReboot) {
  EscLink link(master_port, EscLinkConfig{});
  std::uint8_t transfer_id = 0;
  for (const std::uint32_t uptime : {5U, 6U, 7U, 0U, 1U, 2U, 0U}) {
    sendFrom(esc_port, heartbeat(uptime), 23, transfer_id++);
    link.poll(1 * kMs);
  }
  const EscReport& motor4 = link.report(3);
  EXPECT_TRUE(motor4.node_status_seen);
  EXPECT_EQ(motor4.uptime_s, 0U);
  EXPECT_EQ(motor4.reboots, 0U);  // all at one instant: no count fits them
  EXPECT_EQ(motor4.node_status_count, 7U);
  EXPECT_EQ(link.report(0).reboots, 0U);
  // A heartbeat from a node that is no ESC is no reboot of anything.
  sendFrom(esc_port, heartbeat(9), 60);
  link.poll(2 * kMs);
  EXPECT_EQ(link.counters().other_node_status, 1U);
}

TEST_F(EscLinkTest, HealthAndModeAreReported) {
  EscLink link(master_port, EscLinkConfig{});
  sendFrom(esc_port,
           dronecan::NodeStatus{.uptime_sec = 3,
                                .health = dronecan::NodeStatus::Health::kWarning,
                                .mode = dronecan::NodeStatus::Mode::kMaintenance},
           20);
  bus.setTime(4 * kMs);
  link.poll(4 * kMs);
  EXPECT_EQ(link.report(0).health, 1);
  EXPECT_EQ(link.report(0).mode, 2);
  EXPECT_EQ(link.report(0).uptime_s, 3U);
}

TEST_F(EscLinkTest, RawCommandOrArmingStatusFromAnotherNodeRevealsASecondMaster) {
  EscLink link(master_port, EscLinkConfig{});
  EXPECT_EQ(link.lastForeignMasterNs(), 0);
  EXPECT_EQ(link.foreignMasterTransfers(), 0U);
  // A disarmed master broadcasting DISARMED is a master too: it would disarm our ESCs.
  bus.setTime(1 * kMs);
  sendFrom(esc_port, dronecan::ArmingStatus{.status = 0}, 12, 0, 16);
  link.poll(1 * kMs);
  EXPECT_EQ(link.counters().foreign_arming_status, 1U);
  EXPECT_EQ(link.lastForeignMasterNs(), 1 * kMs);
  EXPECT_EQ(link.lastForeignMasterNode(), 12);

  dronecan::RawCommand command;
  command.count = 4;
  bus.setTime(7 * kMs);
  sendFrom(esc_port, command, 11, 0, 0);
  link.poll(8 * kMs);
  EXPECT_EQ(link.counters().foreign_raw_commands, 1U);
  EXPECT_EQ(link.foreignMasterTransfers(), 2U);
  EXPECT_EQ(link.lastForeignMasterNs(), 7 * kMs);
  EXPECT_EQ(link.lastForeignMasterNode(), 11);
  // Our own sends are never counted (the transport does not hand them back).
  ASSERT_EQ(link.sendRawCommand({1, 2, 3, 4}), SendResult::kSent);
  ASSERT_EQ(link.sendArmingStatus(false), SendResult::kSent);
  link.poll(9 * kMs);
  EXPECT_EQ(link.foreignMasterTransfers(), 2U);
}

TEST_F(EscLinkTest, FramesWithOurOwnNodeIdAreANodeIdClash) {
  EscLink link(master_port, EscLinkConfig{});
  dronecan::RawCommand command;
  command.count = 4;
  bus.setTime(3 * kMs);
  sendFrom(esc_port, command, 10, 0, 0);  // a second daemon with our node id
  link.poll(3 * kMs);
  EXPECT_EQ(link.counters().own_node_id_frames, 1U);
  EXPECT_EQ(link.counters().foreign_raw_commands, 1U);
  EXPECT_EQ(link.lastForeignMasterNs(), 3 * kMs);
}

TEST_F(EscLinkTest, PollTakesAtMostItsLimitOfFrames) {
  EscLinkConfig config;
  config.max_frames_per_poll = 4;
  EscLink link(master_port, config);
  for (std::uint8_t i = 0; i < 6; ++i) {
    sendFrom(esc_port, heartbeat(i), 20, i);
  }
  link.poll(1 * kMs);
  EXPECT_EQ(link.report(0).node_status_count, 4U);
  EXPECT_EQ(link.counters().poll_limit_hits, 1U);
  link.poll(2 * kMs);
  EXPECT_EQ(link.report(0).node_status_count, 6U);
  EXPECT_EQ(link.counters().poll_limit_hits, 1U);
}

// A transport that fails every send in a given way.
class FailingTransport final : public CanTransport {
 public:
  explicit FailingTransport(SendResult result) : result_(result) {}
  SendResult send(const CanFrame&) noexcept override { return result_; }
  bool receive(CanFrame&) noexcept override { return false; }
  const TransportCounters& counters() const noexcept override { return counters_; }

 private:
  SendResult result_;
  TransportCounters counters_{};
};

TEST(EscLinkSendFailure, DroppedAndFailedSendsAreCountedApart) {
  FailingTransport full(SendResult::kDroppedQueueFull);
  EscLink dropping(full, EscLinkConfig{});
  EXPECT_EQ(dropping.sendRawCommand({0, 0, 0, 0}), SendResult::kDroppedQueueFull);
  EXPECT_EQ(dropping.counters().send_dropped, 1U);
  EXPECT_EQ(dropping.counters().raw_commands_sent, 0U);

  FailingTransport down(SendResult::kInterfaceDown);
  EscLink failing(down, EscLinkConfig{});
  EXPECT_EQ(failing.sendArmingStatus(true), SendResult::kInterfaceDown);
  EXPECT_EQ(failing.counters().send_failed, 1U);
  EXPECT_EQ(failing.counters().arming_sent, 0U);
}

TEST(EscLinkSendFailure, AnInvalidOwnNodeIdSendsNothing) {
  MemoryCanBus bus;
  MemoryCanBus::Port& port = bus.addPort();
  EscLinkConfig config;
  config.own_node_id = 0;  // anonymous: not allowed for a master
  EscLink link(port, config);
  EXPECT_EQ(link.sendRawCommand({0, 0, 0, 0}), SendResult::kError);
  EXPECT_EQ(link.counters().send_failed, 1U);
  EXPECT_EQ(port.counters().frames_sent, 0U);
}

}  // namespace
}  // namespace qrecover::can
