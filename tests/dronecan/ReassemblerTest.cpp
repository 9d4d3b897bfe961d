#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <numeric>
#include <vector>

#include "can/dronecan/ArmingStatus.hpp"
#include "can/dronecan/EscStatus.hpp"
#include "can/dronecan/Reassembler.hpp"
#include "can/dronecan/TransferEncoder.hpp"
#include "tests/dronecan/FrameHelpers.hpp"

namespace qrecover::dronecan {
namespace {

using test::bytesOf;

constexpr std::int64_t kMs = 1'000'000;

// A 3-frame transfer of 14 bytes, as esc.Status makes, from `source` with transfer id `tid`.
std::vector<can::CanFrame> statusFrames(std::uint8_t source, std::uint8_t tid,
                                        std::uint8_t first_byte = 0x10, std::int64_t start_ns = 0) {
  std::vector<std::uint8_t> payload(EscStatus::kMaxPayloadBytes);
  std::iota(payload.begin(), payload.end(), first_byte);
  std::array<can::CanFrame, 3> frames{};
  const std::size_t count = encodeTransfer(
      EscStatus::kDescriptor, {.priority = 24, .source_node_id = source, .transfer_id = tid},
      payload, frames);
  EXPECT_EQ(count, 3U);
  for (std::size_t i = 0; i < count; ++i) {
    frames[i].timestamp_ns = start_ns + static_cast<std::int64_t>(i) * kMs;
  }
  return {frames.begin(), frames.begin() + static_cast<std::ptrdiff_t>(count)};
}

std::vector<std::uint8_t> statusPayload(std::uint8_t first_byte = 0x10) {
  std::vector<std::uint8_t> payload(EscStatus::kMaxPayloadBytes);
  std::iota(payload.begin(), payload.end(), first_byte);
  return payload;
}

std::vector<std::uint8_t> payloadOf(const RxResult& result) {
  return {result.transfer.payload.begin(), result.transfer.payload.end()};
}

class DroneCanReassembler : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(rx_.registerType(EscStatus::kDescriptor));
    ASSERT_TRUE(rx_.registerType(ArmingStatus::kDescriptor));
    ASSERT_TRUE(rx_.registerType(kHelloType));
  }

  // Feeds frames in order; returns the outcomes.
  std::vector<RxOutcome> feed(const std::vector<can::CanFrame>& frames) {
    std::vector<RxOutcome> outcomes;
    for (const can::CanFrame& frame : frames) {
      last_ = rx_.accept(frame);
      outcomes.push_back(last_.outcome);
    }
    return outcomes;
  }

  static constexpr DataTypeDescriptor kHelloType{
      .data_type_id = 20000, .signature = 0x0123'4567'89AB'CDEFULL, .max_payload_bytes = 7};

  Reassembler rx_;
  RxResult last_;
};

using enum RxOutcome;

TEST_F(DroneCanReassembler, AcceptsTheReferenceSingleFrame) {
  const std::vector<std::uint8_t> data{'h', 'e', 'l', 'l', 'o', 0xD4};
  const RxResult result = rx_.accept(test::makeFrame(0x104E202A, data, 5 * kMs));
  ASSERT_EQ(result.outcome, kTransferComplete);
  EXPECT_EQ(result.transfer.data_type_id, 20000);
  EXPECT_EQ(result.transfer.source_node_id, 42);
  EXPECT_EQ(result.transfer.priority, 16);
  EXPECT_EQ(result.transfer.transfer_id, 20);
  EXPECT_EQ(result.transfer.timestamp_ns, 5 * kMs);
  EXPECT_EQ(payloadOf(result), bytesOf("hello"));
  EXPECT_EQ(rx_.activeSessions(), 0U);
}

TEST_F(DroneCanReassembler, ReassemblesAMultiFrameTransfer) {
  const std::vector<can::CanFrame> frames = statusFrames(20, 9, 0x10, 100 * kMs);
  EXPECT_EQ(feed(frames), (std::vector<RxOutcome>{kAccepted, kAccepted, kTransferComplete}));
  EXPECT_EQ(payloadOf(last_), statusPayload());
  EXPECT_EQ(last_.transfer.source_node_id, 20);
  EXPECT_EQ(last_.transfer.transfer_id, 9);
  EXPECT_EQ(last_.transfer.priority, 24);
  EXPECT_EQ(last_.transfer.timestamp_ns, 100 * kMs);  // the first frame's
  EXPECT_EQ(rx_.stats().count(kTransferComplete), 1U);
  EXPECT_EQ(rx_.stats().sessions_started, 1U);
  EXPECT_EQ(rx_.activeSessions(), 0U);
}

TEST_F(DroneCanReassembler, RejectsACorruptedCrc) {
  std::vector<can::CanFrame> frames = statusFrames(20, 1);
  frames[1].data[3] ^= 0x04;
  EXPECT_EQ(feed(frames), (std::vector<RxOutcome>{kAccepted, kAccepted, kCrcMismatch}));
  EXPECT_EQ(rx_.stats().count(kCrcMismatch), 1U);
  EXPECT_EQ(rx_.stats().count(kTransferComplete), 0U);
  EXPECT_EQ(rx_.activeSessions(), 0U);
}

TEST_F(DroneCanReassembler, SeedsTheCrcWithTheRegisteredSignature) {
  Reassembler other;
  DataTypeDescriptor wrong = EscStatus::kDescriptor;
  wrong.signature ^= 1U;
  ASSERT_TRUE(other.registerType(wrong));
  RxResult result;
  for (const can::CanFrame& frame : statusFrames(20, 1)) {
    result = other.accept(frame);
  }
  EXPECT_EQ(result.outcome, kCrcMismatch);
}

TEST_F(DroneCanReassembler, RejectsAWrongToggle) {
  std::vector<can::CanFrame> frames = statusFrames(20, 1);
  frames[1].data[7] ^= 0x20;
  // The second frame is refused; the third, toggle 0, is not the expected 1 either.
  EXPECT_EQ(feed(frames), (std::vector<RxOutcome>{kAccepted, kToggleError, kToggleError}));
  EXPECT_EQ(rx_.stats().count(kToggleError), 2U);
  EXPECT_EQ(rx_.stats().count(kTransferComplete), 0U);
}

TEST_F(DroneCanReassembler, RejectsAFirstFrameWithToggleSet) {
  std::vector<can::CanFrame> frames = statusFrames(20, 1);
  frames[0].data[7] |= 0x20;
  EXPECT_EQ(rx_.accept(frames[0]).outcome, kToggleError);
  EXPECT_EQ(rx_.activeSessions(), 0U);
}

TEST_F(DroneCanReassembler, SurvivesAFrameDeliveredTwice) {
  const std::vector<can::CanFrame> frames = statusFrames(20, 1);
  EXPECT_EQ(feed({frames[0], frames[1], frames[1], frames[2]}),
            (std::vector<RxOutcome>{kAccepted, kAccepted, kToggleError, kTransferComplete}));
  EXPECT_EQ(payloadOf(last_), statusPayload());
}

TEST_F(DroneCanReassembler, RejectsAMissingStart) {
  const std::vector<can::CanFrame> frames = statusFrames(20, 1);
  EXPECT_EQ(feed({frames[1], frames[2]}), (std::vector<RxOutcome>{kMissingStart, kMissingStart}));
  EXPECT_EQ(rx_.stats().count(kMissingStart), 2U);
}

TEST_F(DroneCanReassembler, RejectsOutOfOrderFrames) {
  const std::vector<can::CanFrame> frames = statusFrames(20, 1);
  EXPECT_EQ(feed({frames[0], frames[2], frames[1]}),
            (std::vector<RxOutcome>{kAccepted, kToggleError, kAccepted}));
  EXPECT_EQ(rx_.stats().count(kTransferComplete), 0U);
  // The next transfer from the node replaces the broken one and completes.
  EXPECT_EQ(feed(statusFrames(20, 2, 0x10, 10 * kMs)),
            (std::vector<RxOutcome>{kAccepted, kAccepted, kTransferComplete}));
  EXPECT_EQ(rx_.stats().restarts, 1U);
}

TEST_F(DroneCanReassembler, RejectsAContinuationOfAnotherTransfer) {
  const std::vector<can::CanFrame> first = statusFrames(20, 1);
  const std::vector<can::CanFrame> second = statusFrames(20, 2);
  EXPECT_EQ(feed({first[0], second[1], first[1], first[2]}),
            (std::vector<RxOutcome>{kAccepted, kTransferIdMismatch, kAccepted, kTransferComplete}));
  EXPECT_EQ(rx_.stats().count(kTransferIdMismatch), 1U);
}

TEST_F(DroneCanReassembler, ANewStartWithAnotherTransferIdRestartsTheSession) {
  const std::vector<can::CanFrame> first = statusFrames(20, 1, 0x10);
  const std::vector<can::CanFrame> second = statusFrames(20, 2, 0x40);
  EXPECT_EQ(
      feed({first[0], first[1], second[0], second[1], second[2]}),
      (std::vector<RxOutcome>{kAccepted, kAccepted, kAccepted, kAccepted, kTransferComplete}));
  EXPECT_EQ(payloadOf(last_), statusPayload(0x40));
  EXPECT_EQ(last_.transfer.transfer_id, 2);
  EXPECT_EQ(rx_.stats().restarts, 1U);
}

TEST_F(DroneCanReassembler, CompletesInterleavedTransfersFromTwoNodes) {
  const std::vector<can::CanFrame> a = statusFrames(20, 4, 0x10);
  const std::vector<can::CanFrame> b = statusFrames(21, 4, 0x80);
  std::vector<RxResult> results;
  for (std::size_t i = 0; i < a.size(); ++i) {
    results.push_back(rx_.accept(a[i]));
    if (results.back().outcome == kTransferComplete) {
      EXPECT_EQ(results.back().transfer.source_node_id, 20);
      EXPECT_EQ(payloadOf(results.back()), statusPayload(0x10));
    }
    results.push_back(rx_.accept(b[i]));
    if (results.back().outcome == kTransferComplete) {
      EXPECT_EQ(results.back().transfer.source_node_id, 21);
      EXPECT_EQ(payloadOf(results.back()), statusPayload(0x80));
    }
  }
  EXPECT_EQ(rx_.stats().count(kTransferComplete), 2U);
  EXPECT_EQ(results[4].outcome, kTransferComplete);
  EXPECT_EQ(results[5].outcome, kTransferComplete);
}

TEST_F(DroneCanReassembler, DropsATimedOutPartialTransferWhenTheNextFrameArrives) {
  std::vector<can::CanFrame> frames = statusFrames(20, 1);
  frames[1].timestamp_ns = 2'500 * kMs;  // past the default 2 s
  frames[2].timestamp_ns = 2'501 * kMs;
  EXPECT_EQ(feed(frames), (std::vector<RxOutcome>{kAccepted, kMissingStart, kMissingStart}));
  EXPECT_EQ(rx_.stats().timeouts, 1U);
  EXPECT_EQ(rx_.activeSessions(), 0U);
}

TEST_F(DroneCanReassembler, ACompleteTransferWithinTheTimeoutIsKept) {
  std::vector<can::CanFrame> frames = statusFrames(20, 1);
  frames[1].timestamp_ns = 1'000 * kMs;
  frames[2].timestamp_ns = 2'000 * kMs;  // exactly the timeout: still in time
  EXPECT_EQ(feed(frames), (std::vector<RxOutcome>{kAccepted, kAccepted, kTransferComplete}));
  EXPECT_EQ(rx_.stats().timeouts, 0U);
}

TEST_F(DroneCanReassembler, ExpireDropsTimedOutPartialTransfers) {
  const std::vector<can::CanFrame> frames = statusFrames(20, 1);
  ASSERT_EQ(rx_.accept(frames[0]).outcome, kAccepted);
  EXPECT_EQ(rx_.expire(1'900 * kMs), 0U);
  EXPECT_EQ(rx_.activeSessions(), 1U);
  EXPECT_EQ(rx_.expire(2'100 * kMs), 1U);
  EXPECT_EQ(rx_.activeSessions(), 0U);
  EXPECT_EQ(rx_.stats().timeouts, 1U);
  EXPECT_EQ(rx_.accept(frames[1]).outcome, kMissingStart);
}

TEST(DroneCanReassemblerConfig, TimeoutIsConfigurable) {
  Reassembler rx(ReassemblerConfig{.transfer_timeout_ns = 10 * kMs});
  ASSERT_TRUE(rx.registerType(EscStatus::kDescriptor));
  std::vector<can::CanFrame> frames = statusFrames(20, 1);
  frames[1].timestamp_ns = 11 * kMs;
  EXPECT_EQ(rx.accept(frames[0]).outcome, kAccepted);
  EXPECT_EQ(rx.accept(frames[1]).outcome, kMissingStart);
  EXPECT_EQ(rx.stats().timeouts, 1U);
}

TEST_F(DroneCanReassembler, RejectsAnOverLongMultiFrameTransfer) {
  Reassembler rx;
  DataTypeDescriptor smaller = EscStatus::kDescriptor;
  smaller.max_payload_bytes = 10;
  ASSERT_TRUE(rx.registerType(smaller));
  const std::vector<can::CanFrame> frames = statusFrames(20, 1);  // 14 bytes
  EXPECT_EQ(rx.accept(frames[0]).outcome, kAccepted);             // 5 bytes
  EXPECT_EQ(rx.accept(frames[1]).outcome, kPayloadTooLong);       // 12 bytes
  EXPECT_EQ(rx.accept(frames[2]).outcome, kMissingStart);         // the session is gone
  EXPECT_EQ(rx.stats().count(kPayloadTooLong), 1U);
  EXPECT_EQ(rx.activeSessions(), 0U);
}

TEST_F(DroneCanReassembler, RejectsAnOverLongSingleFrame) {
  const std::vector<std::uint8_t> data{0xFF, 0x00, 0xC0};  // two bytes for a one-byte type
  const std::uint32_t id = (7U << 24) | (1100U << 8) | 10U;
  EXPECT_EQ(rx_.accept(test::makeFrame(id, data)).outcome, kPayloadTooLong);
}

TEST_F(DroneCanReassembler, RejectsAnUnknownType) {
  const std::vector<std::uint8_t> data{0x01, 0xC0};
  EXPECT_EQ(rx_.accept(test::makeFrame((16U << 24) | (1030U << 8) | 10U, data)).outcome,
            kUnknownType);
  EXPECT_EQ(rx_.stats().count(kUnknownType), 1U);
}

TEST_F(DroneCanReassembler, CountsServiceAndAnonymousFramesAsUnsupported) {
  const std::vector<std::uint8_t> data{0x01, 0xC0};
  EXPECT_EQ(rx_.accept(test::makeFrame(0x104E202AU | 0x80U, data)).outcome, kServiceFrame);
  EXPECT_EQ(rx_.accept(test::makeFrame(0x104E2000U, data)).outcome, kAnonymousFrame);
  EXPECT_EQ(rx_.stats().count(kServiceFrame), 1U);
  EXPECT_EQ(rx_.stats().count(kAnonymousFrame), 1U);
}

TEST_F(DroneCanReassembler, RejectsMalformedFrames) {
  can::CanFrame empty = test::makeFrame(0x104E202A, {});
  EXPECT_EQ(rx_.accept(empty).outcome, kMalformed);
  can::CanFrame too_long = test::makeFrame(0x104E202A, std::vector<std::uint8_t>{0xC0});
  too_long.dlc = 9;
  EXPECT_EQ(rx_.accept(too_long).outcome, kMalformed);
  can::CanFrame wide = test::makeFrame(0x304E202A, std::vector<std::uint8_t>{0xC0});
  EXPECT_EQ(rx_.accept(wide).outcome, kMalformed);
  // A first frame of a multi-frame transfer with no room for the CRC.
  const std::uint32_t status_id = (24U << 24) | (1034U << 8) | 20U;
  EXPECT_EQ(rx_.accept(test::makeFrame(status_id, std::vector<std::uint8_t>{0x12, 0x80})).outcome,
            kMalformed);
  EXPECT_EQ(rx_.stats().count(kMalformed), 4U);
}

TEST_F(DroneCanReassembler, RunsOutOfSessions) {
  for (std::uint8_t node = 1; node <= Reassembler::kMaxSessions; ++node) {
    ASSERT_EQ(rx_.accept(statusFrames(node, 0)[0]).outcome, kAccepted);
  }
  const std::uint8_t one_too_many = Reassembler::kMaxSessions + 1;
  EXPECT_EQ(rx_.accept(statusFrames(one_too_many, 0)[0]).outcome, kNoFreeSession);
  EXPECT_EQ(rx_.stats().count(kNoFreeSession), 1U);
  // Single-frame transfers need no session.
  const std::vector<std::uint8_t> armed{0xFF, 0xC0};
  EXPECT_EQ(rx_.accept(test::makeFrame((7U << 24) | (1100U << 8) | 10U, armed)).outcome,
            kTransferComplete);
}

constexpr std::array<std::uint8_t, 4> kEscs{20, 21, 22, 23};

TEST_F(DroneCanReassembler, UnknownSourcesNeverTakeAReservedSession) {
  for (const std::uint8_t esc : kEscs) {
    ASSERT_TRUE(rx_.reserveSession(esc));
  }
  // Start frames from every other node id: only the twelve shared sessions fill up.
  std::size_t accepted = 0;
  for (std::uint8_t node = 30; node < 127; ++node) {
    accepted += rx_.accept(statusFrames(node, 0)[0]).outcome == kAccepted ? 1U : 0U;
  }
  EXPECT_EQ(accepted, Reassembler::kMaxSessions - 4);
  EXPECT_EQ(rx_.stats().count(kNoFreeSession), 97U - accepted);
  // The reserved nodes still get their transfers through, each in its own session.
  for (const std::uint8_t esc : kEscs) {
    const auto outcomes = feed(statusFrames(esc, 3, esc));
    EXPECT_EQ(outcomes, (std::vector<RxOutcome>{kAccepted, kAccepted, kTransferComplete})) << +esc;
    EXPECT_EQ(payloadOf(last_), statusPayload(esc));
  }
  // Interleaved: all four under way at once.
  std::vector<std::vector<can::CanFrame>> transfers;
  for (const std::uint8_t esc : kEscs) {
    transfers.push_back(statusFrames(esc, 4, esc));
  }
  for (std::size_t frame = 0; frame < 3; ++frame) {
    for (const auto& transfer : transfers) {
      EXPECT_EQ(rx_.accept(transfer[frame]).outcome, frame < 2 ? kAccepted : kTransferComplete);
    }
  }
}

TEST_F(DroneCanReassembler, AReservedSourceFallsBackToASharedSession) {
  ASSERT_TRUE(rx_.reserveSession(20));
  // Two multi-frame types under way from node 20: the second takes a shared session.
  ASSERT_EQ(rx_.accept(statusFrames(20, 0)[0]).outcome, kAccepted);
  constexpr DataTypeDescriptor kLongType{
      .data_type_id = 20001, .signature = 0x1122'3344'5566'7788ULL, .max_payload_bytes = 20};
  ASSERT_TRUE(rx_.registerType(kLongType));
  const std::vector<std::uint8_t> payload(20, 0x55);
  std::array<can::CanFrame, 4> frames{};
  const std::size_t count = encodeTransfer(
      kLongType, {.priority = 24, .source_node_id = 20, .transfer_id = 0}, payload, frames);
  ASSERT_GT(count, 1U);
  EXPECT_EQ(rx_.accept(frames[0]).outcome, kAccepted);
  EXPECT_EQ(rx_.activeSessions(), 2U);
}

TEST(DroneCanReassemblerReservation, RefusesDuplicatesInvalidIdsAndOverflow) {
  Reassembler rx;
  EXPECT_FALSE(rx.reserveSession(0));
  EXPECT_FALSE(rx.reserveSession(128));
  EXPECT_TRUE(rx.reserveSession(20));
  EXPECT_FALSE(rx.reserveSession(20));
  for (std::uint8_t node = 21; node < 20 + Reassembler::kMaxReservedSessions; ++node) {
    EXPECT_TRUE(rx.reserveSession(node));
  }
  EXPECT_FALSE(rx.reserveSession(100));
}

TEST_F(DroneCanReassembler, CountsEveryFrameOnce) {
  std::vector<can::CanFrame> frames = statusFrames(20, 1);
  frames[1].data[7] ^= 0x20;
  feed(frames);
  feed(statusFrames(21, 1));
  std::uint64_t sum = 0;
  for (const std::uint64_t n : rx_.stats().by_outcome) {
    sum += n;
  }
  EXPECT_EQ(rx_.stats().frames, 6U);
  EXPECT_EQ(sum, 6U);
}

TEST(DroneCanReassemblerRegistration, RefusesDuplicatesOversizeAndOverflow) {
  Reassembler rx;
  EXPECT_TRUE(rx.registerType(EscStatus::kDescriptor));
  EXPECT_FALSE(rx.registerType(EscStatus::kDescriptor));
  EXPECT_FALSE(rx.registerType(
      {.data_type_id = 1, .signature = 0, .max_payload_bytes = Reassembler::kMaxPayloadBytes + 1}));
  for (std::uint16_t id = 2; id < 2 + Reassembler::kMaxDataTypes - 1; ++id) {
    EXPECT_TRUE(rx.registerType({.data_type_id = id, .signature = id, .max_payload_bytes = 8}));
  }
  EXPECT_FALSE(rx.registerType({.data_type_id = 999, .signature = 0, .max_payload_bytes = 8}));
}

}  // namespace
}  // namespace qrecover::dronecan
