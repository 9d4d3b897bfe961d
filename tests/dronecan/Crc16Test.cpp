#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "can/dronecan/Crc16.hpp"
#include "tests/dronecan/FrameHelpers.hpp"

namespace qrecover::dronecan {
namespace {

using test::bytesOf;

// Check values of CRC-16-CCITT-FALSE, as in libcanard tests/test_crc.cpp (docs/REFERENCE.md §3).
TEST(DroneCanCrc16, CheckValueOf123456789) {
  Crc16 crc;
  crc.add(bytesOf("123456789"));
  EXPECT_EQ(crc.value(), 0x29B1);
}

TEST(DroneCanCrc16, CheckValueOf123) {
  Crc16 crc;
  crc.add(bytesOf("123"));
  EXPECT_EQ(crc.value(), 0x5BCE);
}

TEST(DroneCanCrc16, EmptyInputLeavesTheInitialValue) {
  EXPECT_EQ(Crc16{}.value(), 0xFFFF);
}

TEST(DroneCanCrc16, ByteAtATimeEqualsSpan) {
  Crc16 by_byte;
  for (const std::uint8_t byte : bytesOf("123456789")) {
    by_byte.add(byte);
  }
  EXPECT_EQ(by_byte.value(), 0x29B1);
}

TEST(DroneCanCrc16, SignatureIsFedLeastSignificantByteFirstBeforeThePayload) {
  const std::uint64_t signature = 0x0807'0605'0403'0201ULL;
  const std::vector<std::uint8_t> payload = bytesOf("payload");
  std::vector<std::uint8_t> stream = {0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08};
  stream.insert(stream.end(), payload.begin(), payload.end());
  Crc16 reference;
  reference.add(stream);

  EXPECT_EQ(transferCrc(signature, payload), reference.value());
}

TEST(DroneCanCrc16, DifferentSignaturesGiveDifferentCrcs) {
  const std::vector<std::uint8_t> payload = bytesOf("same payload");
  EXPECT_NE(transferCrc(0x217F'5C87'D7EC'951DULL, payload),
            transferCrc(0xA9AF'28AE'A2FB'B254ULL, payload));
}

}  // namespace
}  // namespace qrecover::dronecan
