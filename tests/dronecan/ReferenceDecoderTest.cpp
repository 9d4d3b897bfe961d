// The reference decoder the fuzz target holds the codec to (tests/support/DroneCanReference.hpp):
// first against the hand-worked layouts of the DSDL, so that it is right on its own, then against
// what the production encoder writes for many messages.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "can/dronecan/EscStatus.hpp"
#include "can/dronecan/NodeStatus.hpp"
#include "can/dronecan/RawCommand.hpp"
#include "tests/support/DroneCanReference.hpp"

namespace qrecover::dronecan {
namespace {

namespace ref = testing::reference;

float halfOf(std::uint16_t bits) {
  const std::array<std::uint8_t, 2> bytes{static_cast<std::uint8_t>(bits & 0xFFU),
                                          static_cast<std::uint8_t>(bits >> 8U)};
  return *ref::BitStream(bytes).float16();
}

TEST(DroneCanReference, Float16FromItsDefinition) {
  EXPECT_EQ(halfOf(0x3C00), 1.0F);
  EXPECT_EQ(halfOf(0xC000), -2.0F);
  EXPECT_EQ(halfOf(0x4C00), 16.0F);
  EXPECT_EQ(halfOf(0x5CA9), 298.25F);
  EXPECT_EQ(halfOf(0x7BFF), 65504.0F);
  EXPECT_EQ(halfOf(0x0001), std::ldexp(1.0F, -24));  // the least subnormal
  EXPECT_EQ(halfOf(0x03FF), std::ldexp(1023.0F, -24));
  EXPECT_TRUE(std::signbit(halfOf(0x8000)));
  EXPECT_EQ(halfOf(0x7C00), INFINITY);
  EXPECT_TRUE(std::isnan(halfOf(0x7E00)));
}

TEST(DroneCanReference, EscStatusFromTheHandLayout) {
  // error_count 0x01020304, 16 V, -2.5 A, 298.25 K, rpm -1000, 100 %, index 3 (EscStatusTest).
  const std::vector<std::uint8_t> payload{0x04, 0x03, 0x02, 0x01, 0x00, 0x4C, 0x00,
                                          0xC1, 0xA9, 0x5C, 0x18, 0xFC, 0xF2, 0x0C};
  const auto status = ref::decodeEscStatus(payload);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->error_count, 0x01020304U);
  EXPECT_EQ(status->voltage_v, 16.0F);
  EXPECT_EQ(status->current_a, -2.5F);
  EXPECT_EQ(status->temperature_k, 298.25F);
  EXPECT_EQ(status->rpm, -1000);
  EXPECT_EQ(status->power_rating_pct, 100U);
  EXPECT_EQ(status->esc_index, 3U);
  EXPECT_FALSE(ref::decodeEscStatus(std::span(payload).first(13)));  // 104 of its 110 bits
}

TEST(DroneCanReference, NodeStatusAndRawCommandFromTheHandLayout) {
  const std::vector<std::uint8_t> node{0x78, 0x56, 0x34, 0x12, 0x55, 0xEF, 0xBE};
  const auto status = ref::decodeNodeStatus(node);
  ASSERT_TRUE(status);
  EXPECT_EQ(status->uptime_s, 0x12345678U);
  EXPECT_EQ(status->health, 1U);
  EXPECT_EQ(status->mode, 2U);
  EXPECT_EQ(status->sub_mode, 5U);
  EXPECT_EQ(status->vendor_specific_status_code, 0xBEEFU);
  // {-1000, -8192, 1000, 8191} as int14 (EscLinkTest's worked frame).
  const std::vector<std::uint8_t> raw{0x18, 0xF0, 0x02, 0x0E, 0x80, 0xFF, 0xDF};
  const auto command = ref::decodeRawCommand(raw);
  ASSERT_TRUE(command);
  ASSERT_EQ(command->count, 4U);
  EXPECT_EQ(command->cmd[0], -1000);
  EXPECT_EQ(command->cmd[1], -8192);
  EXPECT_EQ(command->cmd[2], 1000);
  EXPECT_EQ(command->cmd[3], 8191);
}

TEST(DroneCanReference, AgreesWithTheProductionEncoder) {
  std::mt19937 random(18);
  for (int i = 0; i < 2'000; ++i) {
    EscStatus status;
    status.error_count = static_cast<std::uint32_t>(random());
    status.voltage_v = std::uniform_real_distribution<float>(-70000.0F, 70000.0F)(random);
    status.current_a = std::uniform_real_distribution<float>(-1e-3F, 1e-3F)(random);
    status.temperature_k = std::uniform_real_distribution<float>(0.0F, 500.0F)(random);
    status.rpm = std::uniform_int_distribution<std::int32_t>(-131072, 131071)(random);
    status.power_rating_pct = static_cast<std::uint8_t>(random() % 128U);
    status.esc_index = static_cast<std::uint8_t>(random() % 32U);
    std::array<std::uint8_t, EscStatus::kMaxPayloadBytes> buffer{};
    const auto length = status.encode(buffer);
    ASSERT_TRUE(length);
    const auto want = EscStatus::decode(std::span(buffer).first(*length));
    const auto got = ref::decodeEscStatus(std::span(buffer).first(*length));
    ASSERT_TRUE(want && got);
    EXPECT_EQ(got->error_count, want->error_count);
    EXPECT_TRUE(ref::sameFloat(got->voltage_v, want->voltage_v)) << got->voltage_v;
    EXPECT_TRUE(ref::sameFloat(got->current_a, want->current_a)) << got->current_a;
    EXPECT_TRUE(ref::sameFloat(got->temperature_k, want->temperature_k));
    EXPECT_EQ(got->rpm, status.rpm);
    EXPECT_EQ(got->power_rating_pct, status.power_rating_pct);
    EXPECT_EQ(got->esc_index, status.esc_index);
  }
}

}  // namespace
}  // namespace qrecover::dronecan
