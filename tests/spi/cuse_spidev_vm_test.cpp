// The emulator's CUSE spidev device (tools/emulator/imu/CuseSpidev.hpp) driven through the kernel
// by SpidevBus, the daemon's own spidev backend, and by raw spidev ioctls. Needs root and
// /dev/cuse: runs in the test VM (label vcan).
//
// The peripheral is a 128-byte register file with the ICM-42688-P's framing: the first byte of an
// assertion is the address, bit 7 set for a read; the following bytes read or write consecutive
// registers (auto-increment). Its log records what each assertion clocked out.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <linux/spi/spidev.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "spi/SpidevBus.hpp"
#include "tools/emulator/imu/CuseSpidev.hpp"

namespace {

using qrecover::emu::CuseSpidev;
using qrecover::emu::LockedSpiBus;
using qrecover::spi::SpidevBus;
using Bytes = std::vector<std::uint8_t>;

constexpr std::uint8_t kRead = 0x80;

class RegisterFile final : public qrecover::spi::SpiBus {
 public:
  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override {
    log.emplace_back(tx.begin(), tx.end());
    if (failing) {
      return false;
    }
    if (tx.empty()) {
      return true;
    }
    const bool read = (tx[0] & kRead) != 0;
    const std::size_t address = tx[0] & 0x7FU;
    rx[0] = 0;
    for (std::size_t i = 1; i < tx.size(); ++i) {
      std::uint8_t& reg = registers[(address + i - 1) % registers.size()];
      if (read) {
        rx[i] = reg;
      } else {
        reg = tx[i];
        rx[i] = 0;
      }
    }
    return true;
  }

  std::array<std::uint8_t, 128> registers{};
  std::vector<Bytes> log;
  bool failing = false;
};

bool exists(const std::string& path) {
  struct stat status {};
  return ::stat(path.c_str(), &status) == 0;
}

class CuseSpidevTest : public ::testing::Test {
 protected:
  void SetUp() override {
    static int counter = 0;
    name_ = "spidev-qrecover-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    for (std::size_t i = 0; i < file_.registers.size(); ++i) {
      file_.registers[i] = static_cast<std::uint8_t>(0xC0U ^ i);
    }
    std::string error;
    device_ = CuseSpidev::start(name_, locked_, &error);
    ASSERT_NE(device_, nullptr) << error;
    ASSERT_EQ(device_->devicePath(), "/dev/" + name_);
  }

  // What the peripheral saw, taken under the server's lock.
  std::vector<Bytes> log() {
    const std::lock_guard lock(mutex_);
    return file_.log;
  }
  void clearLog() {
    const std::lock_guard lock(mutex_);
    file_.log.clear();
  }
  void setFailing(bool failing) {
    const std::lock_guard lock(mutex_);
    file_.failing = failing;
  }
  std::uint8_t reg(std::size_t address) {
    const std::lock_guard lock(mutex_);
    return file_.registers[address];
  }

  // A raw descriptor on the device, for the ioctls SpidevBus does not make.
  int openRaw() {
    const int fd = ::open(device_->devicePath().c_str(), O_RDWR | O_CLOEXEC);
    EXPECT_GE(fd, 0) << std::strerror(errno);
    fds_.push_back(fd);
    return fd;
  }

  void TearDown() override {
    for (const int fd : fds_) {
      ::close(fd);
    }
  }

  std::string name_;
  RegisterFile file_;
  std::mutex mutex_;
  LockedSpiBus locked_{file_, mutex_};
  std::unique_ptr<CuseSpidev> device_;
  std::vector<int> fds_;
};

SpidevBus openBus(const std::string& path, int mode = 3, std::uint32_t speed_hz = 10'000'000) {
  std::string error;
  auto bus = SpidevBus::open(path, mode, speed_hz, &error);
  EXPECT_TRUE(bus.has_value()) << error;
  return std::move(*bus);
}

spi_ioc_transfer xfer(const void* tx, void* rx, std::uint32_t len, bool cs_change = false) {
  spi_ioc_transfer x{};
  x.tx_buf = reinterpret_cast<std::uintptr_t>(tx);
  x.rx_buf = reinterpret_cast<std::uintptr_t>(rx);
  x.len = len;
  x.cs_change = cs_change ? 1 : 0;
  return x;
}

TEST_F(CuseSpidevTest, SpidevBusOpensAndSetsModeAndSpeed) {
  SpidevBus bus = openBus(device_->devicePath(), 3, 12'000'000);
  EXPECT_EQ(bus.mode(), 3);
  EXPECT_EQ(bus.speedHz(), 12'000'000U);
  EXPECT_EQ(device_->mode(), 3U);
  EXPECT_EQ(device_->speedHz(), 12'000'000U);
  EXPECT_TRUE(log().empty());  // set-up ioctls never reach the peripheral
}

TEST_F(CuseSpidevTest, SingleTransfersWriteAndReadRegisters) {
  SpidevBus bus = openBus(device_->devicePath());
  const Bytes write = {0x10, 1, 2, 3, 4};
  Bytes rx(write.size(), 0xEE);
  ASSERT_TRUE(bus.transfer(write, rx));
  EXPECT_EQ(rx, Bytes({0, 0, 0, 0, 0}));
  EXPECT_EQ(reg(0x10), 1);
  EXPECT_EQ(reg(0x13), 4);
  EXPECT_EQ(reg(0x14), 0xC0 ^ 0x14);

  const Bytes read = {0x10 | kRead, 0, 0, 0, 0, 0};
  rx.assign(read.size(), 0xEE);
  ASSERT_TRUE(bus.transfer(read, rx));
  EXPECT_EQ(rx, Bytes({0, 1, 2, 3, 4, 0xC0 ^ 0x14}));

  EXPECT_EQ(log(), std::vector<Bytes>({write, read}));
  EXPECT_EQ(bus.counters().transfers, 2U);
  EXPECT_EQ(bus.counters().errors, 0U);
  const auto counters = device_->counters();
  EXPECT_EQ(counters.messages, 2U);
  EXPECT_EQ(counters.transfers, 2U);
  EXPECT_EQ(counters.bytes, 11U);
  EXPECT_EQ(counters.errors, 0U);
}

TEST_F(CuseSpidevTest, MessageWithoutCsChangeIsOneAssertion) {
  const int fd = openRaw();
  // A read command, three bytes clocked in with zeros out (tx_buf 0), one byte each way.
  const std::uint8_t command = 0x20 | kRead;
  std::array<std::uint8_t, 3> data{};
  const std::uint8_t last_out = 0x55;
  std::uint8_t last_in = 0;
  std::array<spi_ioc_transfer, 3> message{xfer(&command, nullptr, 1), xfer(nullptr, data.data(), 3),
                                          xfer(&last_out, &last_in, 1)};
  ASSERT_EQ(::ioctl(fd, SPI_IOC_MESSAGE(3), message.data()), 5) << std::strerror(errno);
  EXPECT_EQ(log(), std::vector<Bytes>({{command, 0, 0, 0, 0x55}}));
  EXPECT_EQ(data, (std::array<std::uint8_t, 3>{0xC0 ^ 0x20, 0xC0 ^ 0x21, 0xC0 ^ 0x22}));
  EXPECT_EQ(last_in, 0xC0 ^ 0x23);
  EXPECT_EQ(device_->counters().messages, 1U);
  EXPECT_EQ(device_->counters().transfers, 1U);
}

TEST_F(CuseSpidevTest, CsChangeSplitsTheMessageIntoAssertions) {
  const int fd = openRaw();
  const std::uint8_t command = 0x20 | kRead;
  std::array<std::uint8_t, 3> data{};
  const std::uint8_t last_out = 0x55;
  std::uint8_t last_in = 0xEE;
  // cs_change after the first transfer: the read command stands alone, then a write to
  // register 0 (the next assertion begins with the address byte 0 clocked out from tx_buf 0).
  // cs_change on the last transfer does not add an assertion.
  std::array<spi_ioc_transfer, 3> message{xfer(&command, nullptr, 1, true),
                                          xfer(nullptr, data.data(), 3),
                                          xfer(&last_out, &last_in, 1, true)};
  ASSERT_EQ(::ioctl(fd, SPI_IOC_MESSAGE(3), message.data()), 5) << std::strerror(errno);
  EXPECT_EQ(log(), std::vector<Bytes>({{command}, {0, 0, 0, 0x55}}));
  EXPECT_EQ(reg(0), 0);
  EXPECT_EQ(reg(1), 0);
  EXPECT_EQ(reg(2), 0x55);
  EXPECT_EQ(data, (std::array<std::uint8_t, 3>{0, 0, 0}));
  EXPECT_EQ(last_in, 0);

  // cs_change on every transfer: three assertions.
  clearLog();
  message[1].cs_change = 1;
  ASSERT_EQ(::ioctl(fd, SPI_IOC_MESSAGE(3), message.data()), 5) << std::strerror(errno);
  EXPECT_EQ(log(), std::vector<Bytes>({{command}, {0, 0, 0}, {0x55}}));
  EXPECT_EQ(device_->counters().messages, 2U);
  EXPECT_EQ(device_->counters().transfers, 5U);
}

TEST_F(CuseSpidevTest, ModeSpeedBitsAndLsbFirstThroughIoctls) {
  const int fd = openRaw();
  std::uint8_t mode8 = 0;
  ASSERT_EQ(::ioctl(fd, SPI_IOC_WR_MODE, &mode8), 0) << std::strerror(errno);
  mode8 = 0xFF;
  ASSERT_EQ(::ioctl(fd, SPI_IOC_RD_MODE, &mode8), 0);
  EXPECT_EQ(mode8, 0);
  std::uint32_t mode32 = SPI_MODE_3;
  ASSERT_EQ(::ioctl(fd, SPI_IOC_WR_MODE32, &mode32), 0);
  mode32 = 0;
  ASSERT_EQ(::ioctl(fd, SPI_IOC_RD_MODE32, &mode32), 0);
  EXPECT_EQ(mode32, SPI_MODE_3);
  ASSERT_EQ(::ioctl(fd, SPI_IOC_RD_MODE, &mode8), 0);
  EXPECT_EQ(mode8, 3);
  mode8 = SPI_CS_HIGH;  // not a bit of the emulated controller
  EXPECT_EQ(::ioctl(fd, SPI_IOC_WR_MODE, &mode8), -1);
  EXPECT_EQ(errno, EINVAL);
  EXPECT_EQ(device_->mode(), 3U);

  std::uint32_t speed = 24'000'000;
  ASSERT_EQ(::ioctl(fd, SPI_IOC_WR_MAX_SPEED_HZ, &speed), 0);
  speed = 0;
  ASSERT_EQ(::ioctl(fd, SPI_IOC_RD_MAX_SPEED_HZ, &speed), 0);
  EXPECT_EQ(speed, 24'000'000U);
  speed = 0;
  EXPECT_EQ(::ioctl(fd, SPI_IOC_WR_MAX_SPEED_HZ, &speed), -1);
  EXPECT_EQ(errno, EINVAL);
  EXPECT_EQ(device_->speedHz(), 24'000'000U);

  std::uint8_t bits = 8;
  EXPECT_EQ(::ioctl(fd, SPI_IOC_WR_BITS_PER_WORD, &bits), 0);
  bits = 16;
  EXPECT_EQ(::ioctl(fd, SPI_IOC_WR_BITS_PER_WORD, &bits), -1);
  EXPECT_EQ(errno, EINVAL);
  bits = 0;
  ASSERT_EQ(::ioctl(fd, SPI_IOC_RD_BITS_PER_WORD, &bits), 0);
  EXPECT_EQ(bits, 8);

  std::uint8_t lsb_first = 1;
  EXPECT_EQ(::ioctl(fd, SPI_IOC_WR_LSB_FIRST, &lsb_first), -1);
  EXPECT_EQ(errno, EINVAL);
  ASSERT_EQ(::ioctl(fd, SPI_IOC_RD_LSB_FIRST, &lsb_first), 0);
  EXPECT_EQ(lsb_first, 0);

  std::uint32_t unknown = 0;
  EXPECT_EQ(::ioctl(fd, _IOR(SPI_IOC_MAGIC, 9, std::uint32_t), &unknown), -1);
  EXPECT_EQ(errno, ENOTTY);
  EXPECT_EQ(device_->counters().rejected, 5U);
  EXPECT_TRUE(log().empty());
}

TEST_F(CuseSpidevTest, PeripheralFailureGivesEioAndSpidevBusCountsIt) {
  SpidevBus bus = openBus(device_->devicePath());
  const Bytes tx = {0x75 | kRead, 0};
  Bytes rx(2);
  setFailing(true);
  EXPECT_FALSE(bus.transfer(tx, rx));
  EXPECT_EQ(bus.counters().transfers, 1U);
  EXPECT_EQ(bus.counters().errors, 1U);
  EXPECT_EQ(bus.counters().last_errno, EIO);
  EXPECT_EQ(device_->counters().errors, 1U);

  // A failing first assertion ends the message: the second never reaches the peripheral.
  const int fd = openRaw();
  const std::uint8_t one = 0x01;
  std::array<spi_ioc_transfer, 2> message{xfer(&one, nullptr, 1, true), xfer(&one, nullptr, 1)};
  EXPECT_EQ(::ioctl(fd, SPI_IOC_MESSAGE(2), message.data()), -1);
  EXPECT_EQ(errno, EIO);
  EXPECT_EQ(log().size(), 2U);

  setFailing(false);
  ASSERT_TRUE(bus.transfer(tx, rx));
  EXPECT_EQ(rx, Bytes({0, 0xC0 ^ 0x75}));
  EXPECT_EQ(bus.counters().errors, 1U);
  EXPECT_EQ(device_->counters().errors, 2U);
}

TEST_F(CuseSpidevTest, MessagesAboveTheLimitGiveEmsgsize) {
  SpidevBus bus = openBus(device_->devicePath());
  Bytes tx(CuseSpidev::kMaxMessageBytes, 0);
  tx[0] = kRead;
  Bytes rx(tx.size());
  EXPECT_TRUE(bus.transfer(tx, rx));  // exactly the limit goes through
  tx.push_back(0);
  rx.push_back(0);
  EXPECT_FALSE(bus.transfer(tx, rx));
  EXPECT_EQ(bus.counters().last_errno, EMSGSIZE);

  // The limit is on the whole message, not on each transfer.
  const int fd = openRaw();
  Bytes first(4000);
  Bytes second(100);
  std::array<spi_ioc_transfer, 2> message{xfer(first.data(), nullptr, 4000, true),
                                          xfer(second.data(), nullptr, 100)};
  EXPECT_EQ(::ioctl(fd, SPI_IOC_MESSAGE(2), message.data()), -1);
  EXPECT_EQ(errno, EMSGSIZE);

  // Too many transfers for one FUSE ioctl retry.
  std::vector<spi_ioc_transfer> many(CuseSpidev::kMaxTransfersPerMessage + 1,
                                     xfer(first.data(), nullptr, 1));
  EXPECT_EQ(::ioctl(fd, SPI_IOC_MESSAGE(CuseSpidev::kMaxTransfersPerMessage + 1), many.data()), -1);
  EXPECT_EQ(errno, EMSGSIZE);
  many.pop_back();
  EXPECT_EQ(::ioctl(fd, SPI_IOC_MESSAGE(CuseSpidev::kMaxTransfersPerMessage), many.data()),
            static_cast<int>(CuseSpidev::kMaxTransfersPerMessage));

  Bytes big(CuseSpidev::kMaxMessageBytes + 1);
  EXPECT_EQ(::read(fd, big.data(), big.size()), -1);
  EXPECT_EQ(errno, EMSGSIZE);
  EXPECT_EQ(device_->counters().rejected, 4U);
  EXPECT_EQ(log().size(), 2U);  // the 64 transfers without cs_change are one assertion
}

TEST_F(CuseSpidevTest, ReadAndWriteAreHalfDuplexTransfers) {
  const int fd = openRaw();
  const Bytes write = {0x30, 7, 8};
  ASSERT_EQ(::write(fd, write.data(), write.size()), 3) << std::strerror(errno);
  EXPECT_EQ(reg(0x30), 7);
  EXPECT_EQ(reg(0x31), 8);
  Bytes in(4, 0xEE);
  ASSERT_EQ(::read(fd, in.data(), in.size()), 4) << std::strerror(errno);
  EXPECT_EQ(in, Bytes({0, 0, 0, 0}));  // zeros out: a write of zeros to register 0
  EXPECT_EQ(log(), std::vector<Bytes>({write, {0, 0, 0, 0}}));
}

TEST_F(CuseSpidevTest, StopRemovesTheNodeAndFailsOpenDescriptors) {
  const std::string path = device_->devicePath();
  const int fd = openRaw();
  ASSERT_TRUE(exists(path));
  device_->stop();
  EXPECT_FALSE(exists(path));
  std::uint8_t mode = 0;
  EXPECT_EQ(::ioctl(fd, SPI_IOC_RD_MODE, &mode), -1);
  std::printf("ioctl on a stopped device: %s\n", std::strerror(errno));
  device_->stop();  // idempotent
  device_.reset();
  EXPECT_FALSE(exists(path));
}

TEST_F(CuseSpidevTest, StartingTheSameNameTwiceFails) {
  RegisterFile other;
  std::string error;
  EXPECT_EQ(CuseSpidev::start(name_, other, &error), nullptr);
  EXPECT_EQ(error, "CUSE spidev \"/dev/" + name_ +
                       "\": the node already exists (another device of that name)");
  // The first device still serves.
  SpidevBus bus = openBus(device_->devicePath());
  Bytes rx(2);
  EXPECT_TRUE(bus.transfer(Bytes{0x01 | kRead, 0}, rx));
  EXPECT_EQ(rx[1], 0xC0 ^ 0x01);
  EXPECT_TRUE(other.log.empty());
}

// Writes a counter to two registers and reads it back, `pairs` times; returns the failures.
int writeReadPairs(SpidevBus& bus, int pairs) {
  std::array<std::uint8_t, 3> tx{};
  std::array<std::uint8_t, 3> rx{};
  int wrong = 0;
  for (int i = 0; i < pairs; ++i) {
    const auto low = static_cast<std::uint8_t>(i & 0xFF);
    const auto high = static_cast<std::uint8_t>(i >> 8);
    tx = {0x40, low, high};
    if (!bus.transfer(tx, rx)) {
      ++wrong;
      continue;
    }
    tx = {0x40 | kRead, 0, 0};
    if (!bus.transfer(tx, rx) || rx[1] != low || rx[2] != high) {
      ++wrong;
    }
  }
  return wrong;
}

double secondsSince(std::chrono::steady_clock::time_point begin) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

TEST_F(CuseSpidevTest, TenThousandTransfersBackToBack) {
  SpidevBus bus = openBus(device_->devicePath());
  // Client and server on whichever CPUs the scheduler picks: a few, for the figure.
  constexpr int kFloatingPairs = 100;
  auto begin = std::chrono::steady_clock::now();
  EXPECT_EQ(writeReadPairs(bus, kFloatingPairs), 0);
  const double floating_s = secondsSince(begin);

  // Client and server on one CPU, as the HIL set-up serves the daemon's loop CPU.
  cpu_set_t saved;
  ASSERT_EQ(::sched_getaffinity(0, sizeof saved, &saved), 0);
  const int cpu = ::sched_getcpu();
  ASSERT_GE(cpu, 0);
  cpu_set_t one;
  CPU_ZERO(&one);
  CPU_SET(static_cast<std::size_t>(cpu), &one);
  ASSERT_EQ(::sched_setaffinity(0, sizeof one, &one), 0);
  std::string error;
  ASSERT_TRUE(device_->pinServerThread(cpu, &error)) << error;
  constexpr int kPairs = 5000;
  begin = std::chrono::steady_clock::now();
  EXPECT_EQ(writeReadPairs(bus, kPairs), 0);
  const double pinned_s = secondsSince(begin);
  ASSERT_EQ(::sched_setaffinity(0, sizeof saved, &saved), 0);

  constexpr int kTotal = 2 * (kFloatingPairs + kPairs);
  EXPECT_EQ(bus.counters().transfers, static_cast<std::uint64_t>(kTotal));
  EXPECT_EQ(bus.counters().errors, 0U);
  EXPECT_EQ(device_->counters().transfers, static_cast<std::uint64_t>(kTotal));
  EXPECT_EQ(device_->counters().bytes, 3U * kTotal);
  std::printf(
      "CUSE spidev, server and client on one CPU: %d transfers in %.3f s = %.0f/s "
      "(%.1f us each)\n",
      2 * kPairs, pinned_s, 2 * kPairs / pinned_s, pinned_s * 1e6 / (2 * kPairs));
  std::printf(
      "CUSE spidev, CPUs left to the scheduler: %d transfers in %.3f s = %.0f/s "
      "(%.1f us each)\n",
      2 * kFloatingPairs, floating_s, 2 * kFloatingPairs / floating_s,
      floating_s * 1e6 / (2 * kFloatingPairs));
}

TEST_F(CuseSpidevTest, PinServerThreadRefusesANonexistentCpu) {
  std::string error;
  EXPECT_FALSE(device_->pinServerThread(-1, &error));
  EXPECT_NE(error.find("no such CPU"), std::string::npos) << error;
  EXPECT_FALSE(device_->pinServerThread(1000, &error));  // not in the VM's two CPUs
  EXPECT_NE(error.find("pin the server thread to CPU 1000: Invalid argument"), std::string::npos)
      << error;
  device_->stop();
  EXPECT_FALSE(device_->pinServerThread(0, &error));
  EXPECT_NE(error.find("the device is stopped"), std::string::npos) << error;
}

}  // namespace
