#include <gtest/gtest.h>

#include "can/dronecan/TailByte.hpp"

namespace qrecover::dronecan {
namespace {

// The tail 0xD4 of the docs/REFERENCE.md §3 example, "hello" + 0xD4.
TEST(DroneCanTailByte, DecodesTheReferenceExample) {
  const TailByte tail = decodeTailByte(0xD4);
  EXPECT_TRUE(tail.start_of_transfer);
  EXPECT_TRUE(tail.end_of_transfer);
  EXPECT_FALSE(tail.toggle);
  EXPECT_EQ(tail.transfer_id, 20);
}

TEST(DroneCanTailByte, SingleFrameTailIsC0OrTransferId) {
  for (std::uint8_t tid = 0; tid < 32; ++tid) {
    EXPECT_EQ(encodeTailByte({.start_of_transfer = true,
                              .end_of_transfer = true,
                              .toggle = false,
                              .transfer_id = tid}),
              0xC0 | tid);
  }
}

TEST(DroneCanTailByte, EachFlagHasItsBit) {
  EXPECT_EQ(encodeTailByte({.start_of_transfer = true}), 0x80);
  EXPECT_EQ(encodeTailByte({.end_of_transfer = true}), 0x40);
  EXPECT_EQ(encodeTailByte({.toggle = true}), 0x20);
  EXPECT_EQ(encodeTailByte({.transfer_id = 31}), 0x1F);
}

TEST(DroneCanTailByte, TransferIdIsMaskedToFiveBits) {
  EXPECT_EQ(encodeTailByte({.transfer_id = 33}), 0x01);
}

TEST(DroneCanTailByte, RoundTripsEveryByte) {
  for (unsigned byte = 0; byte < 256; ++byte) {
    EXPECT_EQ(encodeTailByte(decodeTailByte(static_cast<std::uint8_t>(byte))), byte);
  }
}

}  // namespace
}  // namespace qrecover::dronecan
