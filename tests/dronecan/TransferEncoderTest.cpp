#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <numeric>
#include <vector>

#include "can/dronecan/Crc16.hpp"
#include "can/dronecan/TransferEncoder.hpp"
#include "tests/dronecan/FrameHelpers.hpp"

namespace qrecover::dronecan {
namespace {

using test::bytesOf;
using test::dataOf;

constexpr DataTypeDescriptor kTestType{
    .data_type_id = 20000, .signature = 0x1122'3344'5566'7788ULL, .max_payload_bytes = 64};

TEST(DroneCanTransferEncoder, CountsFrames) {
  EXPECT_EQ(framesForPayload(0), 1U);
  EXPECT_EQ(framesForPayload(7), 1U);
  EXPECT_EQ(framesForPayload(8), 2U);   // 10 bytes with the CRC
  EXPECT_EQ(framesForPayload(12), 2U);  // 14
  EXPECT_EQ(framesForPayload(13), 3U);  // 15
  EXPECT_EQ(framesForPayload(14), 3U);  // esc.Status
  EXPECT_EQ(framesForPayload(35), 6U);  // 20 RawCommand items
}

// docs/REFERENCE.md §3: priority 16, type 20000, source 42, transfer id 20: 0x104E202A, "hello" +
// 0xD4.
TEST(DroneCanTransferEncoder, EncodesTheReferenceSingleFrame) {
  std::array<can::CanFrame, 1> out{};
  const std::vector<std::uint8_t> hello = bytesOf("hello");
  ASSERT_EQ(encodeTransfer(kTestType, {.priority = 16, .source_node_id = 42, .transfer_id = 20},
                           hello, out),
            1U);
  EXPECT_EQ(out[0].id, 0x104E202AU);
  EXPECT_EQ(dataOf(out[0]), (std::vector<std::uint8_t>{'h', 'e', 'l', 'l', 'o', 0xD4}));
  EXPECT_EQ(out[0].timestamp_ns, 0);
}

TEST(DroneCanTransferEncoder, EncodesAnEmptyPayloadAsATailOnlyFrame) {
  std::array<can::CanFrame, 1> out{};
  ASSERT_EQ(
      encodeTransfer(kTestType, {.priority = 0, .source_node_id = 1, .transfer_id = 3}, {}, out),
      1U);
  EXPECT_EQ(dataOf(out[0]), (std::vector<std::uint8_t>{0xC3}));
}

// 12 bytes + CRC = 14 = two full frames.
TEST(DroneCanTransferEncoder, SplitsAMultiFrameTransfer) {
  std::vector<std::uint8_t> payload(12);
  std::iota(payload.begin(), payload.end(), std::uint8_t{0xA0});
  const std::uint16_t crc = transferCrc(kTestType.signature, payload);
  const auto lo = static_cast<std::uint8_t>(crc);
  const auto hi = static_cast<std::uint8_t>(crc >> 8);

  std::array<can::CanFrame, 4> out{};
  ASSERT_EQ(encodeTransfer(kTestType, {.priority = 1, .source_node_id = 2, .transfer_id = 31},
                           payload, out),
            2U);
  EXPECT_EQ(dataOf(out[0]),
            (std::vector<std::uint8_t>{lo, hi, 0xA0, 0xA1, 0xA2, 0xA3, 0xA4, 0x9F}));
  EXPECT_EQ(dataOf(out[1]),
            (std::vector<std::uint8_t>{0xA5, 0xA6, 0xA7, 0xA8, 0xA9, 0xAA, 0xAB, 0x7F}));
}

TEST(DroneCanTransferEncoder, TogglesAlternateFromZero) {
  std::vector<std::uint8_t> payload(40, 0x55);
  std::array<can::CanFrame, 8> out{};
  const std::size_t count = encodeTransfer(
      kTestType, {.priority = 1, .source_node_id = 2, .transfer_id = 0}, payload, out);
  ASSERT_EQ(count, 6U);  // 42 bytes
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint8_t tail = out[i].data[out[i].dlc - 1U];
    EXPECT_EQ((tail & 0x20) != 0, i % 2 == 1) << i;
    EXPECT_EQ((tail & 0x80) != 0, i == 0) << i;
    EXPECT_EQ((tail & 0x40) != 0, i + 1 == count) << i;
    EXPECT_EQ(out[i].dlc, i + 1 == count ? 1U + 42U - 35U : 8U) << i;
  }
}

TEST(DroneCanTransferEncoder, RefusesWhatItCannotEncode) {
  std::vector<std::uint8_t> payload(14, 1);
  std::array<can::CanFrame, 2> two{};
  const can::CanFrame untouched = two[0];
  const TransmitHeader good{.priority = 1, .source_node_id = 2, .transfer_id = 3};
  EXPECT_EQ(encodeTransfer(kTestType, good, payload, two), 0U);  // needs 3 frames
  EXPECT_EQ(two[0], untouched);

  std::array<can::CanFrame, 4> four{};
  EXPECT_EQ(encodeTransfer(kTestType, {.priority = 32, .source_node_id = 2}, payload, four), 0U);
  EXPECT_EQ(encodeTransfer(kTestType, {.priority = 1, .source_node_id = 0}, payload, four), 0U);
  EXPECT_EQ(encodeTransfer(kTestType, {.priority = 1, .source_node_id = 128}, payload, four), 0U);
  EXPECT_EQ(encodeTransfer(kTestType, {.priority = 1, .source_node_id = 2, .transfer_id = 32},
                           payload, four),
            0U);
  const DataTypeDescriptor small{.data_type_id = 1, .signature = 0, .max_payload_bytes = 13};
  EXPECT_EQ(encodeTransfer(small, good, payload, four), 0U);
}

}  // namespace
}  // namespace qrecover::dronecan
