// The StatusBoard: the latest cycle, replies taken by request id, and the listener told of each
// reply as it comes.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "daemon/command/StatusBoard.hpp"

namespace qrecover::daemon {
namespace {

Record reply(std::uint32_t id, EventKind kind = EventKind::kCommandAccepted) {
  return Record::of(EventRecord{.kind = kind, .request_id = id});
}

TEST(StatusBoard, HasNoLatestBeforeTheFirstCycle) {
  StatusBoard board;
  EXPECT_FALSE(board.latest().has_value());
}

TEST(StatusBoard, KeepsTheLatestCycle) {
  StatusBoard board;
  board.update(Record::of(CycleRecord{.cycle = 1}));
  board.update(Record::of(CycleRecord{.cycle = 2, .state = VehicleState::kArmed}));
  const auto before = std::chrono::steady_clock::now();
  board.update(Record::of(CycleRecord{.cycle = 3, .state = VehicleState::kKilled}));
  const auto latest = board.latest();
  ASSERT_TRUE(latest.has_value());
  EXPECT_EQ(latest->cycle.cycle, 3U);
  EXPECT_EQ(latest->cycle.state, VehicleState::kKilled);
  EXPECT_GE(latest->received, before);
  // Events do not replace it.
  board.update(reply(9));
  EXPECT_EQ(board.latest()->cycle.cycle, 3U);
}

TEST(StatusBoard, TakesAReplyOnce) {
  StatusBoard board;
  board.update(reply(7, EventKind::kCommandRefused));
  EXPECT_FALSE(board.takeReply(6).has_value());
  const auto got = board.takeReply(7);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->kind, EventKind::kCommandRefused);
  EXPECT_FALSE(board.takeReply(7).has_value()) << "consumed";
}

TEST(StatusBoard, TellsItsListenerOfEachReplyFromTheUpdatingThread) {
  StatusBoard board;
  std::atomic<int> told{0};
  board.setReplyListener([&told] { ++told; });
  std::thread telemetry([&board] {
    board.update(Record::of(CycleRecord{.cycle = 1}));
    board.update(reply(1));
    board.update(reply(0));  // nobody's
    board.update(reply(2));
  });
  telemetry.join();
  EXPECT_EQ(told.load(), 2);
  EXPECT_TRUE(board.takeReply(2).has_value());
  board.setReplyListener({});
  board.update(reply(3));
  EXPECT_EQ(told.load(), 2) << "a cleared listener is not called";
}

TEST(StatusBoard, IgnoresEventsThatAreNotReplies) {
  StatusBoard board;
  board.update(reply(0));  // request id 0: nobody's
  board.update(Record::of(EventRecord{.kind = EventKind::kStateChanged, .request_id = 4}));
  board.update(Record::of(EventRecord{.kind = EventKind::kSetpointStreamStarted, .request_id = 5}));
  EXPECT_FALSE(board.takeReply(0).has_value());
  EXPECT_FALSE(board.takeReply(4).has_value());
  EXPECT_FALSE(board.takeReply(5).has_value());
}

TEST(StatusBoard, DropsTheOldestRepliesBeyondItsCapacity) {
  StatusBoard board(4);
  for (std::uint32_t id = 1; id <= 6; ++id) {
    board.update(reply(id));
  }
  EXPECT_EQ(board.repliesDropped(), 2U);
  EXPECT_FALSE(board.takeReply(1).has_value());
  EXPECT_FALSE(board.takeReply(2).has_value());
  for (std::uint32_t id = 3; id <= 6; ++id) {
    EXPECT_TRUE(board.takeReply(id).has_value()) << id;
  }
}

TEST(StatusBoard, RejectsZeroCapacity) {
  EXPECT_THROW(StatusBoard{0}, std::invalid_argument);
}

}  // namespace
}  // namespace qrecover::daemon
