// SpidevBus::transfer() allocates nothing and makes one system call: it runs in the SCHED_FIFO
// loop. Proved on the CUSE device in the test VM (root, /dev/cuse), counting the allocations of
// the calling thread only (the CUSE server thread allocates as it likes). A binary of its own:
// qrecover_alloc_counter replaces the global allocation functions.
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <span>
#include <string>

#include "spi/SpidevBus.hpp"
#include "tests/support/AllocationCounter.hpp"
#include "tools/emulator/imu/CuseSpidev.hpp"

namespace {

using qrecover::emu::CuseSpidev;
using qrecover::spi::SpidevBus;

// Answers every byte with its complement.
class Complement final : public qrecover::spi::SpiBus {
 public:
  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override {
    for (std::size_t i = 0; i < tx.size(); ++i) {
      rx[i] = static_cast<std::uint8_t>(~tx[i]);
    }
    return !fail.load();
  }
  std::atomic<bool> fail{false};
};

TEST(SpidevBusAllocation, TransfersAllocateNothing) {
  Complement peripheral;
  std::string error;
  const auto device =
      CuseSpidev::start("spidev-qrecover-alloc-" + std::to_string(::getpid()), peripheral, &error);
  ASSERT_NE(device, nullptr) << error;
  auto bus = SpidevBus::open(device->devicePath(), 3, 24'000'000, &error);
  ASSERT_TRUE(bus.has_value()) << error;

  std::array<std::uint8_t, 16> tx{};
  std::array<std::uint8_t, 16> rx{};
  int wrong = 0;
  const auto before = qrecover::testing::threadAllocationCounts();
  for (int i = 0; i < 200; ++i) {
    tx[0] = static_cast<std::uint8_t>(i);
    if (!bus->transfer(tx, rx) || rx[0] != static_cast<std::uint8_t>(~i)) {
      ++wrong;
    }
  }
  peripheral.fail = true;  // the failure path too
  const bool failed = !bus->transfer(tx, rx);
  const auto used = qrecover::testing::allocationsSince(before);
  EXPECT_EQ(wrong, 0);
  EXPECT_TRUE(failed);
  EXPECT_EQ(bus->counters().errors, 1U);
  EXPECT_EQ(used.allocations, 0U);
  EXPECT_EQ(used.deallocations, 0U);
}

}  // namespace
