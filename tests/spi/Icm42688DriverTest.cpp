// The daemon's ICM-42688-P driver against the register model: bring-up, FIFO parsing, the beat
// of the IMU clock against the loop clock, and every fault with its counted reaction.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "spi/icm42688/Registers.hpp"
#include "tests/spi/Icm42688Harness.hpp"

namespace qrecover::spi::test {
namespace {

namespace icm = icm42688;
using Write = std::pair<std::uint8_t, std::uint8_t>;

std::vector<Write> writesOf(const std::vector<Transfer>& log) {
  std::vector<Write> w;
  for (const Transfer& t : log) {
    if (t.write()) {
      EXPECT_EQ(t.tx.size(), 2U);
      w.emplace_back(t.tx[0], t.tx[1]);
    }
  }
  return w;
}

TEST(Icm42688Driver, InitSequence) {
  Harness h;
  EXPECT_EQ(h.driver.state(), Icm42688State::kReset);
  ASSERT_TRUE(h.runUntilRunning());
  const std::vector<Transfer>& log = h.bus.log;
  const std::vector<Write> expected{
      {0x76, 0x00},  // REG_BANK_SEL = 0
      {0x11, 0x01},  // DEVICE_CONFIG: soft reset
      {0x4E, 0x0F},  // PWR_MGMT0: gyro and accel low-noise
      {0x4C, 0x33},  // INTF_CONFIG0: count in bytes, big-endian; I2C off
      {0x4F, 0x06},  // GYRO_CONFIG0: +-2000 dps, 1 kHz
      {0x50, 0x06},  // ACCEL_CONFIG0: +-16 g, 1 kHz
      {0x5F, 0x07},  // FIFO_CONFIG1: temp, gyro, accel (packet 3)
      {0x60, 0x10},  // FIFO_CONFIG2: watermark 16 bytes (one record per poll)
      {0x61, 0x00},  // FIFO_CONFIG3
      {0x16, 0x40},  // FIFO_CONFIG: stream
      {0x4B, 0x02},  // SIGNAL_PATH_RESET: FIFO flush
  };
  EXPECT_EQ(writesOf(log), expected);

  // Timing: nothing within 1 ms of the reset; nothing within 30 ms of PWR_MGMT0.
  std::size_t i_reset = 0;
  std::size_t i_pwr = 0;
  for (std::size_t i = 0; i < log.size(); ++i) {
    if (log[i].write() && log[i].tx[0] == 0x11) {
      i_reset = i;
    }
    if (log[i].write() && log[i].tx[0] == 0x4E) {
      i_pwr = i;
    }
  }
  ASSERT_LT(i_reset + 1, log.size());
  EXPECT_EQ(log[i_reset + 1].tx[0], 0xF5) << "WHO_AM_I is read first";
  EXPECT_GE(log[i_reset + 1].time_ns - log[i_reset].time_ns, 1'000'000);
  EXPECT_EQ(log[i_reset + 2].tx[0], 0x91) << "DEVICE_CONFIG back to 0";
  EXPECT_EQ(log[i_reset + 3].tx[0], 0xAD) << "INT_STATUS.RESET_DONE";
  EXPECT_EQ(h.model.counters().transfers_in_reset, 0U);
  ASSERT_LT(i_pwr + 1, log.size());
  EXPECT_GE(log[i_pwr + 1].time_ns - log[i_pwr].time_ns, 30'000'000)
      << "no register access during the 30 ms power-up";

  // Every configuration register is read back after the writes, before the flush.
  std::vector<std::uint8_t> reads_after_config;
  for (std::size_t i = i_pwr + 8; i + 1 < log.size(); ++i) {
    EXPECT_FALSE(log[i].write()) << "read-back only between the writes and the flush";
    reads_after_config.push_back(static_cast<std::uint8_t>(log[i].tx[0] & 0x7FU));
  }
  const std::vector<std::uint8_t> read_back{0x4C, 0x4F, 0x50, 0x5F, 0x60, 0x61, 0x16, 0x4E};
  EXPECT_EQ(reads_after_config, read_back);

  EXPECT_EQ(h.driver.counters().resets, 1U);
  EXPECT_EQ(h.driver.counters().fifo_flushes, 1U);
  EXPECT_EQ(h.driver.counters().config_mismatches, 0U);
  EXPECT_EQ(h.driver.lastResetReason(), Icm42688ResetReason::kStartup);
  EXPECT_EQ(h.driver.lastWhoAmI(), 0x47);
  EXPECT_EQ(h.model.sampleRateHz(), 1000);
  EXPECT_STREQ(toString(h.driver.state()), "running");

  // Running: one burst per cycle from INT_STATUS of 4 + 4 x 16 bytes.
  h.bus.log.clear();
  h.cycle();
  ASSERT_EQ(h.bus.log.size(), 1U);
  EXPECT_EQ(h.bus.log[0].tx[0], 0xAD);
  EXPECT_EQ(h.bus.log[0].tx.size(), 4U + 4U * 16U);
  EXPECT_EQ(h.driver.maxPacketsPerBurst(), 4U);
}

TEST(Icm42688Driver, BurstSizedFromOdrAndPollPeriod) {
  Icm42688DriverConfig c;
  c.odr_hz = 8000;
  Harness h(c);
  EXPECT_EQ(h.driver.maxPacketsPerBurst(), 18U);  // 2 x 8 + 2
  EXPECT_EQ(h.driver.samplePeriodNs(), 125'000);
  ASSERT_TRUE(h.runUntilRunning());
  EXPECT_EQ(h.model.sampleRateHz(), 8000);
  EXPECT_EQ(h.model.peekRegister(0, icm::reg::kGyroConfig0), 0x03);
  c.poll_period_ns = 100'000'000;
  Harness slow(c);
  EXPECT_EQ(slow.driver.maxPacketsPerBurst(), Icm42688Driver::kMaxSamplesPerPoll);
}

TEST(Icm42688Driver, KnownRecordsComeOutInSi) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();  // drain what the sample clock pushed
  // Three known samples, one per millisecond, read in one poll.
  const std::array<double, 3> accel{1.0, -2.5, 9.80665};
  const std::array<double, 3> gyro{0.5, -1.0, 2.0};
  for (int i = 0; i < 3; ++i) {
    h.now_ns += 1'000'000;
    h.model.setTime(h.now_ns);
    h.model.pushSample(accel, gyro, 31.0);
  }
  std::array<Icm42688Sample, Icm42688Driver::kMaxSamplesPerPoll> out{};
  ASSERT_EQ(h.driver.poll(h.now_ns, out), 3U);
  for (int i = 0; i < 3; ++i) {
    const Icm42688Sample& s = out[static_cast<std::size_t>(i)];
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(s.accel_m_s2[k], accel[k], kAccelLsb_m_s2);
      EXPECT_NEAR(s.gyro_rad_s[k], gyro[k], kGyroLsb_rad_s);
    }
    EXPECT_NEAR(s.temperature_c, 31.0, 1.0 / 2.07);
    EXPECT_FALSE(s.accel_clipped);
    EXPECT_FALSE(s.gyro_clipped);
    EXPECT_EQ(s.time_ns, h.now_ns - (2 - i) * 1'000'000) << "newest now, one ODR period apart";
  }
}

/// Every sample pushed comes out exactly once, in order, with 0- and 2-sample cycles.
void expectBeatLossless(double ppm) {
  Harness h({}, ppm);
  ASSERT_TRUE(h.runUntilRunning());
  h.collected.clear();
  int zero = 0;
  int two = 0;
  const int pushed_before = h.next_index;
  for (int i = 0; i < 10'000; ++i) {  // 10 s
    const std::size_t n = h.cycle();
    zero += n == 0 ? 1 : 0;
    two += n == 2 ? 1 : 0;
    EXPECT_LE(n, 2U);
  }
  ASSERT_FALSE(h.collected.empty());
  EXPECT_TRUE(h.driver.running());
  const int first = indexOf(h.collected.front());
  EXPECT_LE(first, pushed_before + 1);
  for (std::size_t i = 0; i < h.collected.size(); ++i) {
    ASSERT_EQ(indexOf(h.collected[i]), first + static_cast<int>(i)) << "at " << i;
    if (i > 0) {
      const std::int64_t dt = h.collected[i].time_ns - h.collected[i - 1].time_ns;
      EXPECT_GT(dt, 0);
      EXPECT_LE(dt, 2'000'000);
    }
  }
  const int last = indexOf(h.collected.back());
  EXPECT_EQ(static_cast<std::size_t>(h.next_index - 1 - last),
            h.model.fifoCountBytes() / icm::kPacket3Bytes)
      << "only what is still in the FIFO is missing";
  // 500 ppm over 10 s: 5 samples of beat, each one 0- or 2-sample cycle.
  if (ppm > 0) {
    EXPECT_GE(zero, 4);
    EXPECT_EQ(h.driver.counters().empty_reads, static_cast<std::uint64_t>(zero));
  } else {
    EXPECT_GE(two, 4);
  }
  EXPECT_EQ(h.driver.counters().fifo_overflows, 0U);
  EXPECT_EQ(h.driver.counters().resets, 1U);
  EXPECT_EQ(h.driver.counters().timestamp_gaps, 0U);
  EXPECT_GE(h.driver.counters().config_checks, 99U) << "one register every 100 ms";
}

TEST(Icm42688Driver, BeatSlowImuNeverDuplicates) {
  expectBeatLossless(+500.0);
}

TEST(Icm42688Driver, BeatFastImuNeverDrops) {
  expectBeatLossless(-500.0);
}

TEST(Icm42688Driver, OverflowIsCountedAndFlushed) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  for (int i = 0; i < 10; ++i) {
    h.cycle();
  }
  const int pushed_before = h.next_index;
  const std::size_t returned_before = h.collected.size();
  const std::uint64_t flushed_before = h.model.counters().packets_flushed;
  // The loop stalls for 200 ms: 200 records into a FIFO of 128.
  h.now_ns += 200'000'000;
  h.runImuUntil(h.now_ns);
  EXPECT_EQ(h.model.counters().packets_dropped, 72U);
  for (int i = 0; i < 100; ++i) {
    h.cycle();
  }
  const Icm42688Counters& c = h.driver.counters();
  EXPECT_EQ(c.fifo_overflows, 1U);
  EXPECT_EQ(c.fifo_flushes, 2U);  // bring-up and the overflow
  EXPECT_EQ(c.overflow_samples_discarded, 128U);
  EXPECT_TRUE(h.driver.running());
  // Accounting: every sample pushed since is returned, dropped by the chip, discarded by the
  // flush, or still in the FIFO.
  const std::uint64_t pushed = static_cast<std::uint64_t>(h.next_index - pushed_before);
  const std::uint64_t returned = h.collected.size() - returned_before;
  const std::uint64_t discarded_by_chip = h.model.counters().packets_dropped;
  EXPECT_EQ(pushed, returned + discarded_by_chip + c.overflow_samples_discarded +
                        h.model.fifoCountBytes() / icm::kPacket3Bytes);
  // The burst popped some records before the flush; the model flushed the rest.
  EXPECT_EQ(h.model.counters().packets_flushed - flushed_before + h.driver.maxPacketsPerBurst(),
            c.overflow_samples_discarded);
  EXPECT_GE(returned, 95U) << "normal again";
  EXPECT_EQ(c.timestamp_gaps, 0U) << "a flush restarts the gap detection";
}

TEST(Icm42688Driver, HiddenOverflowShowsAsTimestampGap) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();
  h.now_ns += 200'000'000;
  h.runImuUntil(h.now_ns);
  h.model.pokeRegister(0, icm::reg::kIntStatus, 0);  // a chip that does not say FIFO_FULL
  EXPECT_EQ(h.driver.poll(h.now_ns, h.out), 4U);
  for (int i = 0; i < 100; ++i) {
    h.cycle();
  }
  EXPECT_EQ(h.driver.counters().fifo_overflows, 0U);
  EXPECT_EQ(h.driver.counters().timestamp_gaps, 1U) << "the 72 records dropped in the chip";
  // 128 records waited; the first burst took 4, the next the 124 left behind.
  EXPECT_EQ(h.driver.counters().burst_limit_hits, 1U) << "the backlog is read in the next burst";
  EXPECT_EQ(h.driver.counters().fifo_overflows, 0U);
  EXPECT_TRUE(h.driver.running());
}

TEST(Icm42688Driver, ForcedOverflowFlag) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();
  h.model.forceOverflow();
  h.cycle();
  EXPECT_EQ(h.driver.counters().fifo_overflows, 1U);
  EXPECT_EQ(h.driver.counters().fifo_flushes, 2U);
  EXPECT_EQ(h.cyclesWhileRunning(50), 50);
}

TEST(Icm42688Driver, BacklogIsReadInBurstsWithoutLoss) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();
  h.collected.clear();
  const int first = h.next_index;
  h.now_ns += 10'000'000;  // a 10 ms stall: 10 records, fewer than the FIFO holds
  h.runImuUntil(h.now_ns);
  for (int i = 0; i < 20; ++i) {
    h.cycle();
  }
  EXPECT_GE(h.driver.counters().burst_limit_hits, 1U);
  EXPECT_EQ(h.driver.counters().fifo_overflows, 0U);
  ASSERT_FALSE(h.collected.empty());
  for (std::size_t i = 0; i < h.collected.size(); ++i) {
    EXPECT_EQ(indexOf(h.collected[i]), first + static_cast<int>(i));
  }
}

// A loop that keeps running slow (every cycle 10 ms late, as in the test VM) must not let the
// FIFO fill: the burst grows by what the last one left behind, so nothing overflows.
TEST(Icm42688Driver, ASlowLoopCatchesUpWithoutOverflow) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();
  h.collected.clear();
  const int first = h.next_index;
  for (int i = 0; i < 50; ++i) {
    h.now_ns += 9'000'000;  // 10 ms between polls: 10 records each, the burst holds 4 + backlog
    h.runImuUntil(h.now_ns);
    h.cycle();
  }
  EXPECT_EQ(h.driver.counters().fifo_overflows, 0U);
  EXPECT_GE(h.driver.counters().burst_limit_hits, 1U);
  ASSERT_GT(h.collected.size(), 450U);
  for (std::size_t i = 0; i < h.collected.size(); ++i) {
    ASSERT_EQ(indexOf(h.collected[i]), first + static_cast<int>(i)) << i;
  }
}

TEST(Icm42688Driver, CorruptHeaderIsCountedFlushedAndRecovered) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();
  h.model.corruptNextHeaders(1);
  h.cycle();
  EXPECT_EQ(h.last_cycle_samples, 0U);
  EXPECT_EQ(h.driver.counters().bad_headers, 1U);
  EXPECT_EQ(h.driver.counters().fifo_flushes, 2U);
  const std::size_t before = h.collected.size();
  EXPECT_EQ(h.cyclesWhileRunning(100), 100);
  EXPECT_GE(h.collected.size() - before, 99U);
  EXPECT_EQ(h.driver.counters().resets, 1U);
}

TEST(Icm42688Driver, WrongWhoAmINeverRunsAndRetriesEverySecond) {
  Harness h;
  h.model.setWhoAmI(0x12);
  for (int i = 0; i < 3500; ++i) {  // 3.5 s
    h.cycle();
    ASSERT_FALSE(h.driver.running());
  }
  EXPECT_EQ(h.driver.counters().wrong_who_am_i, 4U);  // at 2 ms, 1.003 s, 2.004 s, 3.005 s
  EXPECT_EQ(h.driver.counters().resets, 4U);
  EXPECT_EQ(h.driver.lastWhoAmI(), 0x12);
  EXPECT_EQ(h.driver.state(), Icm42688State::kWrongDevice);
  std::vector<std::int64_t> who_reads;
  for (const Transfer& t : h.bus.log) {
    if (t.tx[0] == 0xF5) {
      who_reads.push_back(t.time_ns);
    }
  }
  ASSERT_EQ(who_reads.size(), 4U);
  for (std::size_t i = 1; i < who_reads.size(); ++i) {
    EXPECT_GE(who_reads[i] - who_reads[i - 1], 1'000'000'000);
    EXPECT_LE(who_reads[i] - who_reads[i - 1], 1'010'000'000);
  }
  h.model.setWhoAmI(0x47);
  ASSERT_TRUE(h.runUntilRunning(1100));
  EXPECT_EQ(h.driver.lastResetReason(), Icm42688ResetReason::kWrongWhoAmI);
  EXPECT_EQ(h.driver.counters().wrong_who_am_i, 4U);
}

TEST(Icm42688Driver, FrozenSensorIsResetAfterTheLimit) {
  Icm42688DriverConfig c;
  c.frozen_sample_limit = 50;
  Harness h(c);
  ASSERT_TRUE(h.runUntilRunning());
  for (int i = 0; i < 20; ++i) {
    h.cycle();
  }
  const std::size_t before = h.collected.size();
  h.model.setFrozen(true);
  const int cycles = h.cyclesWhileRunning(200);
  h.model.setFrozen(false);
  EXPECT_EQ(cycles, 48);
  // The last live sample starts the run; 48 copies are returned, the 49th trips the limit.
  EXPECT_EQ(h.collected.size() - before, 48U);
  EXPECT_EQ(h.driver.counters().frozen, 1U);
  EXPECT_EQ(h.driver.lastResetReason(), Icm42688ResetReason::kFrozen);
  EXPECT_STREQ(toString(h.driver.lastResetReason()), "frozen");
  ASSERT_TRUE(h.runUntilRunning());
  EXPECT_EQ(h.driver.counters().resets, 2U);
  EXPECT_EQ(h.cyclesWhileRunning(200), 200);
}

TEST(Icm42688Driver, TransferErrorsAreCountedAndManyReset) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();
  h.model.failNextTransfers(3);
  EXPECT_EQ(h.cyclesWhileRunning(20), 20) << "three errors: no reset";
  EXPECT_EQ(h.driver.counters().transfer_errors, 3U);
  EXPECT_EQ(h.driver.counters().resets, 1U);
  h.model.failNextTransfers(20);
  const int cycles = h.cyclesWhileRunning(100);
  EXPECT_EQ(cycles, 10) << "the 11th failure in a row resets";
  EXPECT_EQ(h.driver.counters().failure_resets, 1U);
  EXPECT_EQ(h.driver.lastResetReason(), Icm42688ResetReason::kTooManyFailures);
  ASSERT_TRUE(h.runUntilRunning());
  EXPECT_EQ(h.driver.counters().transfer_errors, 23U);
  EXPECT_EQ(h.model.counters().failed_transfers, 23U);
  EXPECT_EQ(h.driver.counters().resets, 2U);
  EXPECT_EQ(h.cyclesWhileRunning(100), 100);
}

TEST(Icm42688Driver, ConfigChangedBehindTheDriverIsFound) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();
  h.model.pokeRegister(0, icm::reg::kGyroConfig0, 0x26);  // +-1000 dps behind our back
  const int cycles = h.cyclesWhileRunning(1000);
  // Checked one register per 100 ms: GYRO_CONFIG0 is the second of eight.
  EXPECT_GE(cycles, 100);
  EXPECT_LE(cycles, 250);
  EXPECT_EQ(h.driver.counters().config_mismatches, 1U);
  EXPECT_EQ(h.driver.lastResetReason(), Icm42688ResetReason::kConfigCheck);
  ASSERT_TRUE(h.runUntilRunning());
  EXPECT_EQ(h.model.peekRegister(0, icm::reg::kGyroConfig0), 0x06);
  EXPECT_EQ(h.driver.counters().resets, 2U);
}

TEST(Icm42688Driver, ReadBackMismatchResets) {
  // A chip that ignores FIFO_CONFIG1: wrap the model so that writes to it are dropped.
  class IgnoringBus final : public SpiBus {
   public:
    explicit IgnoringBus(emu::Icm42688Model& m) : m_(m) {}
    bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override {
      if (tx.size() == 2 && tx[0] == icm::reg::kFifoConfig1) {
        rx[0] = rx[1] = 0;
        return true;
      }
      return m_.transfer(tx, rx);
    }

   private:
    emu::Icm42688Model& m_;
  };
  emu::Icm42688Model model;
  IgnoringBus bus(model);
  Icm42688Driver driver(bus, {});
  std::array<Icm42688Sample, 8> out{};
  std::int64_t now = 0;
  for (int i = 0; i < 200; ++i) {
    now += 1'000'000;
    model.setTime(now);
    driver.poll(now, out);
  }
  EXPECT_FALSE(driver.running());
  EXPECT_GE(driver.counters().config_mismatches, 3U);
  EXPECT_EQ(driver.counters().resets, driver.counters().config_mismatches + 1U);
  EXPECT_EQ(driver.lastResetReason(), Icm42688ResetReason::kConfigMismatch);
}

TEST(Icm42688Driver, ClippingFlagsAtFullScale) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();
  h.now_ns += 1'000'000;
  h.model.setTime(h.now_ns);
  h.model.pushSample({200.0, 0.0, 0.0}, {0.0, 0.0, 0.0}, 25.0);   // > 16 g
  h.model.pushSample({0.0, 0.0, 0.0}, {0.0, -40.0, 0.0}, 25.0);   // > 2000 deg/s
  h.model.pushSample({150.0, 0.0, 0.0}, {0.0, 34.0, 0.0}, 25.0);  // just inside both
  std::array<Icm42688Sample, Icm42688Driver::kMaxSamplesPerPoll> out{};
  ASSERT_EQ(h.driver.poll(h.now_ns, out), 3U);
  EXPECT_TRUE(out[0].accel_clipped);
  EXPECT_FALSE(out[0].gyro_clipped);
  EXPECT_NEAR(out[0].accel_m_s2[0], 32767 * kAccelLsb_m_s2, 1e-3);
  EXPECT_FALSE(out[1].accel_clipped);
  EXPECT_TRUE(out[1].gyro_clipped);
  EXPECT_NEAR(out[1].gyro_rad_s[1], -32767 * kGyroLsb_rad_s, 1e-4);
  EXPECT_FALSE(out[2].accel_clipped);
  EXPECT_FALSE(out[2].gyro_clipped);
  EXPECT_EQ(h.driver.counters().accel_clipped_samples, 1U);
  EXPECT_EQ(h.driver.counters().gyro_clipped_samples, 1U);
}

TEST(Icm42688Driver, InvalidSampleIsDropped) {
  // The chip marks a sample it has no data for with -32768: overwrite gyro x of the first
  // record of one burst on its way to the driver.
  class MarkingBus final : public SpiBus {
   public:
    explicit MarkingBus(emu::Icm42688Model& m) : m_(m) {}
    bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override {
      const bool ok = m_.transfer(tx, rx);
      if (ok && mark && tx[0] == 0xAD && rx.size() >= 4 + 16 && rx[3] >= 32) {
        rx[4 + 7] = 0x80;  // gyro x high byte
        rx[4 + 8] = 0x00;
        mark = false;
      }
      return ok;
    }
    bool mark = false;

   private:
    emu::Icm42688Model& m_;
  };
  emu::Icm42688Model model;
  MarkingBus bus(model);
  Icm42688Driver driver(bus, {});
  std::array<Icm42688Sample, 8> out{};
  std::int64_t now = 0;
  for (int i = 0; i < 100 && !driver.running(); ++i) {
    now += 1'000'000;
    model.setTime(now);
    driver.poll(now, out);
  }
  ASSERT_TRUE(driver.running());
  now += 1'000'000;
  model.setTime(now);
  model.pushSample({0.0, 0.0, -9.8}, {0.1, 0.0, 0.0}, 25.0);
  model.pushSample({0.0, 0.0, -9.8}, {0.2, 0.0, 0.0}, 25.0);
  bus.mark = true;
  ASSERT_EQ(driver.poll(now, out), 1U);
  EXPECT_NEAR(out[0].gyro_rad_s[0], 0.2, kGyroLsb_rad_s);
  EXPECT_EQ(out[0].time_ns, now) << "the dropped sample keeps its slot in the spacing";
  EXPECT_EQ(driver.counters().invalid_samples, 1U);
  EXPECT_TRUE(driver.running());
}

TEST(Icm42688Driver, SmallOutputSpanDropsTheRestCounted) {
  Harness h;
  ASSERT_TRUE(h.runUntilRunning());
  h.cycle();
  h.now_ns += 1'000'000;
  h.model.setTime(h.now_ns);
  for (int i = 0; i < 3; ++i) {
    h.pushIndexed();
  }
  std::array<Icm42688Sample, 1> out{};
  EXPECT_EQ(h.driver.poll(h.now_ns, out), 1U);
  EXPECT_EQ(h.driver.counters().samples_no_room, 2U);
}

}  // namespace
}  // namespace qrecover::spi::test
