// The ICM-42688-P register model as the chip behaves toward SPI, and the FIFO record codec.
#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <vector>

#include "spi/icm42688/FifoPacket.hpp"
#include "spi/icm42688/Registers.hpp"
#include "tools/emulator/imu/Icm42688Model.hpp"

namespace qrecover::emu {
namespace {

namespace icm = spi::icm42688;

std::uint8_t read1(Icm42688Model& m, std::uint8_t address) {
  const std::array<std::uint8_t, 2> tx{static_cast<std::uint8_t>(address | 0x80U), 0};
  std::array<std::uint8_t, 2> rx{};
  EXPECT_TRUE(m.transfer(tx, rx));
  return rx[1];
}

void write1(Icm42688Model& m, std::uint8_t address, std::uint8_t value) {
  const std::array<std::uint8_t, 2> tx{address, value};
  std::array<std::uint8_t, 2> rx{};
  EXPECT_TRUE(m.transfer(tx, rx));
}

std::vector<std::uint8_t> burst(Icm42688Model& m, std::uint8_t address, std::size_t n) {
  std::vector<std::uint8_t> tx(n + 1, 0);
  tx[0] = static_cast<std::uint8_t>(address | 0x80U);
  std::vector<std::uint8_t> rx(n + 1, 0);
  EXPECT_TRUE(m.transfer(tx, rx));
  return {rx.begin() + 1, rx.end()};
}

/// Sensors on, packet 3 into the FIFO in stream mode.
void streamOn(Icm42688Model& m) {
  write1(m, icm::reg::kPwrMgmt0, 0x0F);
  write1(m, icm::reg::kFifoConfig1, 0x07);
  write1(m, icm::reg::kFifoConfig, 0x40);
}

TEST(FifoPacket, EncodeDecodeRoundTripBigEndian) {
  icm::FifoPacket3 p;
  p.accel = {1, -2, 32767};
  p.gyro = {-32767, 256, -1};
  p.temperature = -5;
  p.timestamp_us = 0xBEEF;
  std::array<std::uint8_t, 16> bytes{};
  icm::encodeFifoPacket3(p, bytes);
  EXPECT_EQ(bytes[0], 0x68);
  EXPECT_EQ(bytes[1], 0x00);  // accel x high byte first
  EXPECT_EQ(bytes[2], 0x01);
  EXPECT_EQ(bytes[9], 0x01);  // gyro y = 0x0100
  EXPECT_EQ(bytes[14], 0xBE);
  EXPECT_EQ(bytes[15], 0xEF);
  const icm::FifoPacket3 q = icm::decodeFifoPacket3(bytes);
  EXPECT_EQ(q.header, p.header);
  EXPECT_EQ(q.accel, p.accel);
  EXPECT_EQ(q.gyro, p.gyro);
  EXPECT_EQ(q.temperature, p.temperature);
  EXPECT_EQ(q.timestamp_us, p.timestamp_us);
  EXPECT_FALSE(icm::hasInvalidSample(q));
  p.gyro[2] = icm::kInvalidSample;
  EXPECT_TRUE(icm::hasInvalidSample(p));
}

TEST(FifoPacket, HeaderValidation) {
  EXPECT_TRUE(icm::isValidPacket3Header(0x68));
  EXPECT_TRUE(icm::isValidPacket3Header(0x6F));   // FSYNC / ODR-change bits are not checked
  EXPECT_FALSE(icm::isValidPacket3Header(0xFF));  // FIFO empty
  EXPECT_FALSE(icm::isValidPacket3Header(0xE8));  // HEADER_MSG
  EXPECT_FALSE(icm::isValidPacket3Header(0x28));  // no accel
  EXPECT_FALSE(icm::isValidPacket3Header(0x78));  // 20-bit packet 4
  EXPECT_FALSE(icm::isValidPacket3Header(0x60));  // no timestamp
}

TEST(Icm42688Model, PowerOnState) {
  Icm42688Model m;
  EXPECT_EQ(read1(m, icm::reg::kWhoAmI), 0x47);
  EXPECT_EQ(read1(m, icm::reg::kIntfConfig0), 0x30);
  EXPECT_EQ(read1(m, icm::reg::kGyroConfig0), 0x06);
  EXPECT_EQ(read1(m, icm::reg::kIntStatus), icm::bit::kResetDone);
  EXPECT_EQ(read1(m, icm::reg::kIntStatus), 0) << "INT_STATUS is clear-on-read";
  EXPECT_EQ(m.sampleRateHz(), 0);
  m.pushSample({0, 0, -9.8}, {0, 0, 0}, 25);
  EXPECT_EQ(m.counters().samples_ignored, 1U);
}

TEST(Icm42688Model, WritesAndReadsAutoIncrement) {
  Icm42688Model m;
  const std::array<std::uint8_t, 3> tx{icm::reg::kGyroConfig0, 0x03, 0x24};
  std::array<std::uint8_t, 3> rx{};
  ASSERT_TRUE(m.transfer(tx, rx));
  EXPECT_EQ(m.peekRegister(0, icm::reg::kGyroConfig0), 0x03);
  EXPECT_EQ(m.peekRegister(0, icm::reg::kAccelConfig0), 0x24);
  const std::vector<std::uint8_t> r = burst(m, icm::reg::kGyroConfig0, 2);
  EXPECT_EQ(r, (std::vector<std::uint8_t>{0x03, 0x24}));
}

TEST(Icm42688Model, BanksAreSeparate) {
  Icm42688Model m;
  write1(m, icm::reg::kRegBankSel, 1);
  write1(m, 0x11, 0xAB);  // bank 1, not DEVICE_CONFIG: no reset
  EXPECT_EQ(read1(m, icm::reg::kRegBankSel), 1);
  EXPECT_EQ(m.counters().resets, 0U);
  EXPECT_EQ(m.peekRegister(1, 0x11), 0xAB);
  write1(m, icm::reg::kRegBankSel, 0);
  EXPECT_EQ(read1(m, 0x11), 0x00);
}

TEST(Icm42688Model, SoftResetSilencesTheChipForOneMillisecond) {
  Icm42688Model m;
  m.setTime(5'000'000);
  streamOn(m);
  EXPECT_EQ(m.sampleRateHz(), 1000);
  write1(m, icm::reg::kDeviceConfig, 0x01);
  EXPECT_EQ(m.counters().resets, 1U);
  EXPECT_TRUE(m.inReset());
  EXPECT_EQ(m.sampleRateHz(), 0);
  m.setTime(5'999'999);
  EXPECT_EQ(read1(m, icm::reg::kWhoAmI), 0x00) << "no answer during the reset";
  m.setTime(6'000'000);
  EXPECT_FALSE(m.inReset());
  EXPECT_EQ(read1(m, icm::reg::kWhoAmI), 0x47);
  EXPECT_EQ(read1(m, icm::reg::kPwrMgmt0), 0x00) << "sensors off after reset";
  EXPECT_EQ(read1(m, icm::reg::kIntStatus) & icm::bit::kResetDone, icm::bit::kResetDone);
}

TEST(Icm42688Model, BurstFromIntStatusDrainsTheFifo) {
  Icm42688Model m;
  streamOn(m);
  m.setTime(1'000'000);
  m.pushSample({0.0, 0.0, 9.80665}, {0.0, 0.0, 0.0}, 25.0);  // accel z = +1 g = 2048 LSB
  m.setTime(2'000'000);
  m.pushSample({0.0, 0.0, -9.80665}, {0.0, 0.0, 0.0}, 25.0);
  EXPECT_EQ(m.fifoCountBytes(), 32U);
  const std::vector<std::uint8_t> r = burst(m, icm::reg::kIntStatus, 3 + 32 + 2);
  EXPECT_EQ(r[0] & icm::bit::kDataRdy, icm::bit::kDataRdy);
  EXPECT_EQ(r[1], 0);
  EXPECT_EQ(r[2], 32);
  EXPECT_EQ(r[3], 0x68);
  EXPECT_EQ(r[3 + 5], 0x08);       // accel z high byte: 2048 = 0x0800
  EXPECT_EQ(r[3 + 16 + 5], 0xF8);  // -2048 = 0xF800
  const std::uint16_t t1 = static_cast<std::uint16_t>((r[3 + 14] << 8) | r[3 + 15]);
  const std::uint16_t t2 = static_cast<std::uint16_t>((r[3 + 16 + 14] << 8) | r[3 + 16 + 15]);
  EXPECT_EQ(t2 - t1, 1000) << "microsecond timestamps";
  EXPECT_EQ(r[3 + 32], 0xFF) << "FIFO_DATA reads 0xFF when empty";
  EXPECT_EQ(m.fifoCountBytes(), 0U);
}

TEST(Icm42688Model, CountInRecordsAndLittleEndian) {
  Icm42688Model m;
  streamOn(m);
  for (int i = 0; i < 20; ++i) {
    m.pushSample({0, 0, 0}, {0, 0, 0}, 25);
  }
  EXPECT_EQ(burst(m, icm::reg::kFifoCountH, 2), (std::vector<std::uint8_t>{0x01, 0x40}));
  write1(m, icm::reg::kIntfConfig0, 0x10);  // count little-endian, bytes
  EXPECT_EQ(burst(m, icm::reg::kFifoCountH, 2), (std::vector<std::uint8_t>{0x40, 0x01}));
  write1(m, icm::reg::kIntfConfig0, 0x70);  // count in records, big-endian
  EXPECT_EQ(burst(m, icm::reg::kFifoCountH, 2), (std::vector<std::uint8_t>{0x00, 20}));
}

TEST(Icm42688Model, OverflowDropsTheOldestRecord) {
  Icm42688Model m;
  streamOn(m);
  for (int i = 0; i < 130; ++i) {
    m.setTime(static_cast<std::int64_t>(i) * 1'000'000);
    m.pushSample({0, 0, 0}, {0, 0, 0}, 25);
  }
  EXPECT_EQ(m.fifoCountBytes(), 2048U);
  EXPECT_EQ(m.counters().packets_dropped, 2U);
  const std::vector<std::uint8_t> r = burst(m, icm::reg::kIntStatus, 3 + 16);
  EXPECT_EQ(r[0] & icm::bit::kFifoFull, icm::bit::kFifoFull);
  const int oldest_us = (r[3 + 14] << 8) | r[3 + 15];
  EXPECT_EQ(oldest_us, 2000) << "records 0 and 1 were dropped";
  write1(m, icm::reg::kSignalPathReset, icm::bit::kFifoFlush);
  EXPECT_EQ(m.fifoCountBytes(), 0U);
  EXPECT_EQ(m.counters().flushes, 1U);
  EXPECT_EQ(m.counters().packets_flushed, 127U);
}

TEST(Icm42688Model, SaturatesAtFullScale) {
  Icm42688Model m;
  streamOn(m);
  m.pushSample({1000.0, -1000.0, 0.0}, {100.0, -100.0, 0.0}, 25.0);
  const std::vector<std::uint8_t> r = burst(m, icm::reg::kAccelDataX1, 12);
  EXPECT_EQ((r[0] << 8) | r[1], 0x7FFF);
  EXPECT_EQ((r[2] << 8) | r[3], 0x8001) << "-32767, never the invalid -32768";
  EXPECT_EQ((r[6] << 8) | r[7], 0x7FFF);
  EXPECT_EQ((r[8] << 8) | r[9], 0x8001);
}

TEST(Icm42688Model, BypassModeKeepsNoFifo) {
  Icm42688Model m;
  write1(m, icm::reg::kPwrMgmt0, 0x0F);
  write1(m, icm::reg::kFifoConfig1, 0x07);
  m.pushSample({0, 0, 0}, {0, 0, 0}, 25);
  EXPECT_EQ(m.fifoCountBytes(), 0U);
  EXPECT_EQ(m.counters().samples_pushed, 1U);
}

TEST(Icm42688Model, FaultInjection) {
  Icm42688Model m;
  m.setWhoAmI(0x12);
  EXPECT_EQ(read1(m, icm::reg::kWhoAmI), 0x12);
  m.failNextTransfers(2);
  const std::array<std::uint8_t, 2> tx{0xF5, 0};
  std::array<std::uint8_t, 2> rx{};
  EXPECT_FALSE(m.transfer(tx, rx));
  EXPECT_FALSE(m.transfer(tx, rx));
  EXPECT_TRUE(m.transfer(tx, rx));
  EXPECT_EQ(m.counters().failed_transfers, 2U);
  streamOn(m);
  m.corruptNextHeaders(1);
  m.pushSample({0, 0, 0}, {0, 0, 0}, 25);
  m.pushSample({0, 0, 0}, {0, 0, 0}, 25);
  m.setFrozen(true);
  m.pushSample({1, 1, 1}, {1, 1, 1}, 25);
  const std::vector<std::uint8_t> r = burst(m, icm::reg::kFifoData, 48);
  EXPECT_EQ(r[0], 0x28);
  EXPECT_EQ(r[16], 0x68);
  EXPECT_EQ(std::vector<std::uint8_t>(r.begin() + 17, r.begin() + 29),
            std::vector<std::uint8_t>(r.begin() + 33, r.begin() + 45))
      << "frozen: the raw values repeat";
  m.forceOverflow();
  EXPECT_EQ(read1(m, icm::reg::kIntStatus) & icm::bit::kFifoFull, icm::bit::kFifoFull);
}

}  // namespace
}  // namespace qrecover::emu
