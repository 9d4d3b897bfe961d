// Single-threaded behaviour of the SPSC ring: order, edges, overflow counting
// and index wrap-around. The concurrent properties are in SpscRingStressTest.

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <type_traits>

#include "daemon/rt/SpscRing.hpp"

namespace qrecover::rt {
namespace {

static_assert(!std::is_copy_constructible_v<SpscRing<int>>);
static_assert(!std::is_copy_assignable_v<SpscRing<int>>);
// The head and tail lines must not be shared with a neighbouring object.
static_assert(alignof(SpscRing<int>) >= kCacheLineSize);
static_assert(sizeof(SpscRing<int>) % kCacheLineSize == 0);

TEST(SpscRing, RejectsCapacityThatIsNotAPowerOfTwo) {
  for (std::size_t bad : {0U, 3U, 6U, 100U, 1023U}) {
    EXPECT_THROW(SpscRing<int>{bad}, std::invalid_argument) << "capacity " << bad;
  }
}

TEST(SpscRing, ReportsItsCapacity) {
  for (std::size_t good : {1U, 2U, 64U, 4096U}) {
    EXPECT_EQ(SpscRing<int>{good}.capacity(), good);
  }
}

TEST(SpscRing, PopsInFifoOrder) {
  SpscRing<int> ring(16);
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(ring.tryPush(i));
  }
  for (int i = 0; i < 10; ++i) {
    int out = -1;
    ASSERT_TRUE(ring.tryPop(out));
    EXPECT_EQ(out, i);
  }
}

TEST(SpscRing, PopOnEmptyFailsAndLeavesOutputUntouched) {
  SpscRing<int> ring(4);
  int out = 42;
  EXPECT_FALSE(ring.tryPop(out));
  EXPECT_EQ(out, 42);

  ASSERT_TRUE(ring.tryPush(7));
  ASSERT_TRUE(ring.tryPop(out));
  EXPECT_FALSE(ring.tryPop(out));  // empty again after draining
  EXPECT_EQ(out, 7);
}

TEST(SpscRing, TellsTheProducerHowFullItIs) {
  SpscRing<int> ring(4);
  EXPECT_EQ(ring.producerFill(), 0U);
  ASSERT_TRUE(ring.tryPush(1));
  ASSERT_TRUE(ring.tryPush(2));
  EXPECT_EQ(ring.producerFill(), 2U);
  int out = 0;
  ASSERT_TRUE(ring.tryPop(out));
  EXPECT_EQ(ring.producerFill(), 1U);
  ASSERT_TRUE(ring.tryPush(3));
  ASSERT_TRUE(ring.tryPush(4));
  ASSERT_TRUE(ring.tryPush(5));
  EXPECT_EQ(ring.producerFill(), 4U);
}

TEST(SpscRing, HoldsExactlyCapacityRecords) {
  SpscRing<int> ring(8);
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(ring.tryPush(i)) << "push " << i;
  }
  EXPECT_FALSE(ring.tryPush(99));

  // One pop frees exactly one slot.
  int out = -1;
  ASSERT_TRUE(ring.tryPop(out));
  EXPECT_EQ(out, 0);
  EXPECT_TRUE(ring.tryPush(8));
  EXPECT_FALSE(ring.tryPush(9));
}

TEST(SpscRing, CapacityOneAlternates) {
  SpscRing<int> ring(1);
  int out = -1;
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(ring.tryPush(i));
    ASSERT_FALSE(ring.tryPush(-i));
    ASSERT_TRUE(ring.tryPop(out));
    ASSERT_EQ(out, i);
    ASSERT_FALSE(ring.tryPop(out));
  }
  EXPECT_EQ(ring.overflowCount(), 100U);
}

TEST(SpscRing, OverflowDropsTheNewRecordsAndCountsThem) {
  SpscRing<int> ring(4);
  EXPECT_EQ(ring.overflowCount(), 0U);
  for (int i = 0; i < 4 + 5; ++i) {
    EXPECT_EQ(ring.tryPush(i), i < 4) << "push " << i;
  }
  EXPECT_EQ(ring.overflowCount(), 5U);

  // The oldest records survive; the dropped ones were the new ones.
  int out = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.tryPop(out));
    EXPECT_EQ(out, i);
  }
  EXPECT_FALSE(ring.tryPop(out));

  // The count accumulates; popping does not reset it.
  for (int i = 0; i < 4 + 2; ++i) {
    ring.tryPush(i);
  }
  EXPECT_EQ(ring.overflowCount(), 7U);
}

TEST(SpscRing, IndicesWrapAroundOverManyCycles) {
  // A small ring cycled a million times, at every fill level from 1 to full,
  // so each slot is reused ~10^5 times and head/tail wrap the mask often.
  constexpr std::size_t kCapacity = 8;
  SpscRing<std::uint64_t> ring(kCapacity);
  std::uint64_t nextPush = 0;
  std::uint64_t nextPop = 0;
  std::size_t mismatches = 0;
  for (std::size_t cycle = 0; cycle < 1'000'000; ++cycle) {
    const std::size_t batch = 1 + cycle % kCapacity;
    for (std::size_t i = 0; i < batch; ++i) {
      if (!ring.tryPush(nextPush++)) {
        ++mismatches;
      }
    }
    std::uint64_t out = 0;
    for (std::size_t i = 0; i < batch; ++i) {
      if (!ring.tryPop(out) || out != nextPop++) {
        ++mismatches;
      }
    }
    if (ring.tryPop(out)) {
      ++mismatches;
    }
  }
  EXPECT_EQ(mismatches, 0U);
  EXPECT_EQ(ring.overflowCount(), 0U);
  EXPECT_EQ(nextPop, nextPush);
}

TEST(SpscRing, CarriesMultiWordRecordsIntact) {
  struct Record {
    std::uint64_t a;
    double b;
    std::uint8_t bytes[13];
  };
  SpscRing<Record> ring(2);
  ASSERT_TRUE(ring.tryPush(Record{1, 2.5, {1, 2, 3}}));
  ASSERT_TRUE(ring.tryPush(Record{3, -4.0, {9}}));
  Record out{};
  ASSERT_TRUE(ring.tryPop(out));
  EXPECT_EQ(out.a, 1U);
  EXPECT_EQ(out.b, 2.5);
  EXPECT_EQ(out.bytes[2], 3);
  ASSERT_TRUE(ring.tryPop(out));
  EXPECT_EQ(out.a, 3U);
  EXPECT_EQ(out.bytes[0], 9);
}

}  // namespace
}  // namespace qrecover::rt
