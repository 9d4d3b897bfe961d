// Proves that Icm42688Driver::poll() allocates nothing once running: 20,000 cycles (with
// overflows, bad headers and transfer errors on the way) against the register model make no
// call to operator new or malloc. A binary of its own because it replaces the global allocation
// functions (tests/support/AllocationCounter).
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <cstdlib>
#include <new>

#include "spi/icm42688/Icm42688Driver.hpp"
#include "tests/support/AllocationCounter.hpp"
#include "tools/emulator/imu/Icm42688Model.hpp"

namespace qrecover::spi {
namespace {

using Counts = qrecover::testing::AllocationCounts;

TEST(Icm42688DriverAlloc, CounterSeesAllocations) {
  const Counts before = qrecover::testing::threadAllocationCounts();
  void* p = ::operator new(16);
  ::operator delete(p);
  EXPECT_EQ(qrecover::testing::allocationsSince(before).allocations, 1U);
}

TEST(Icm42688DriverAlloc, PollAllocatesNothingOnceRunning) {
  emu::Icm42688Model model;
  Icm42688Driver driver(model, {});
  std::array<Icm42688Sample, Icm42688Driver::kMaxSamplesPerPoll> out{};
  std::int64_t now = 0;
  int k = 0;
  auto cycle = [&] {
    now += 1'000'000;
    model.setTime(now);
    if (model.sampleRateHz() > 0) {
      ++k;
      model.pushSample({0.01 * (k % 13), 0.0, -9.8}, {0.001 * (k % 17), 0.0, 0.0}, 30.0);
    }
    return driver.poll(now, out);
  };
  for (int i = 0; i < 200 && !driver.running(); ++i) {
    cycle();
  }
  ASSERT_TRUE(driver.running());
  std::size_t samples = 0;
  const Counts before = qrecover::testing::threadAllocationCounts();
  for (int i = 0; i < 20'000; ++i) {
    if (i % 5000 == 1000) {
      model.forceOverflow();
    }
    if (i % 5000 == 2000) {
      model.corruptNextHeaders(1);
    }
    if (i % 5000 == 3000) {
      model.failNextTransfers(2);
    }
    samples += cycle();
  }
  const Counts during = qrecover::testing::allocationsSince(before);
  EXPECT_EQ(during.allocations, 0U);
  EXPECT_EQ(during.deallocations, 0U);
  EXPECT_GT(samples, 19'000U);
  EXPECT_EQ(driver.counters().fifo_overflows, 4U);
  EXPECT_EQ(driver.counters().bad_headers, 4U);
  EXPECT_EQ(driver.counters().transfer_errors, 8U);
  EXPECT_TRUE(driver.running());
}

}  // namespace
}  // namespace qrecover::spi
