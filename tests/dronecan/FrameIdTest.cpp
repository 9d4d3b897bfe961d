#include <gtest/gtest.h>

#include <optional>

#include "can/dronecan/FrameId.hpp"

namespace qrecover::dronecan {
namespace {

// The frame decode example of docs/REFERENCE.md §3 (PX4 libuavcan frame test).
TEST(DroneCanFrameId, ParsesTheReferenceExample) {
  const std::uint32_t id = 0x104E202A;
  ASSERT_EQ(id, (16U << 24) | (20000U << 8) | 42U);
  EXPECT_EQ(frameKind(id), FrameKind::kMessage);

  const std::optional<MessageFrameId> fields = parseMessageFrameId(id);
  ASSERT_TRUE(fields.has_value());
  EXPECT_EQ(fields->priority, 16);
  EXPECT_EQ(fields->data_type_id, 20000);
  EXPECT_EQ(fields->source_node_id, 42);
}

TEST(DroneCanFrameId, ComposesTheReferenceExample) {
  EXPECT_EQ(composeMessageFrameId({.priority = 16, .data_type_id = 20000, .source_node_id = 42}),
            0x104E202AU);
}

TEST(DroneCanFrameId, ComposesFieldExtremes) {
  EXPECT_EQ(composeMessageFrameId({.priority = 31, .data_type_id = 0xFFFF, .source_node_id = 127}),
            0x1FFF'FF7FU);
  EXPECT_EQ(composeMessageFrameId({.priority = 0, .data_type_id = 0, .source_node_id = 1}), 0x1U);
}

TEST(DroneCanFrameId, RoundTripsEveryPriorityAndNodeId) {
  for (unsigned priority = 0; priority <= 31; ++priority) {
    for (unsigned node = 1; node <= 127; ++node) {
      const MessageFrameId fields{.priority = static_cast<std::uint8_t>(priority),
                                  .data_type_id = 1034,
                                  .source_node_id = static_cast<std::uint8_t>(node)};
      const std::optional<std::uint32_t> id = composeMessageFrameId(fields);
      ASSERT_TRUE(id.has_value());
      EXPECT_EQ(parseMessageFrameId(*id), fields);
    }
  }
}

TEST(DroneCanFrameId, RejectsOutOfRangeFields) {
  EXPECT_FALSE(composeMessageFrameId({.priority = 32, .data_type_id = 1, .source_node_id = 1}));
  EXPECT_FALSE(composeMessageFrameId({.priority = 0, .data_type_id = 1, .source_node_id = 0}));
  EXPECT_FALSE(composeMessageFrameId({.priority = 0, .data_type_id = 1, .source_node_id = 128}));
}

TEST(DroneCanFrameId, RecognisesServiceFrames) {
  const std::uint32_t service = 0x104E202AU | kServiceNotMessageBit;
  EXPECT_EQ(frameKind(service), FrameKind::kService);
  EXPECT_FALSE(parseMessageFrameId(service).has_value());
}

TEST(DroneCanFrameId, RecognisesAnonymousFrames) {
  const std::uint32_t anonymous = 0x104E2000U;  // source node id 0
  EXPECT_EQ(frameKind(anonymous), FrameKind::kAnonymousMessage);
  EXPECT_FALSE(parseMessageFrameId(anonymous).has_value());
}

TEST(DroneCanFrameId, RejectsIdsWiderThan29Bits) {
  EXPECT_FALSE(parseMessageFrameId(0x2000'0001U).has_value());
}

}  // namespace
}  // namespace qrecover::dronecan
