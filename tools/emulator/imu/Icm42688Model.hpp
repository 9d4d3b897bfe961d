#pragma once
// Register-level model of a TDK InvenSense ICM-42688-P as the chip behaves toward SPI
// (datasheet DS-000347; facts in REFERENCE.md section 4). It is itself a spi::SpiBus, so the
// daemon's driver talks to it in-process in tests, and the emulator's CUSE server hands it the
// bytes of each spidev message.
//
// What is modelled (user bank 0; banks 1-4 are stored only):
// - transfer: byte 0 = address, bit 7 = read. Reads and writes auto-increment the address,
//   except that reading FIFO_DATA (0x30) keeps popping FIFO bytes, so a burst from
//   INT_STATUS|0x80 returns INT_STATUS, FIFO_COUNTH, FIFO_COUNTL, then FIFO bytes. FIFO_DATA on
//   an empty FIFO reads 0xFF. INT_STATUS is clear-on-read. WHO_AM_I reads 0x47.
// - DEVICE_CONFIG bit 0: soft reset. All registers to their reset values, sensors off, FIFO
//   cleared; for 1 ms the chip does not answer (reads return 0x00, writes are ignored), then
//   INT_STATUS.RESET_DONE is set and the timestamp counter restarts at 0.
// - PWR_MGMT0 (sensors on/off), GYRO_CONFIG0/ACCEL_CONFIG0 (full scale, ODR), FIFO_CONFIG
//   (stream vs bypass), FIFO_CONFIG1 (packet 3 needs accel and gyro), INTF_CONFIG0 (FIFO count
//   in bytes or records, count and data endianness), FIFO_CONFIG2/3 (watermark -> FIFO_THS),
//   SIGNAL_PATH_RESET bit 1 (FIFO flush).
// - Overflow in stream mode: the chip keeps the newest data; when a new record does not fit,
//   the OLDEST record is dropped, INT_STATUS.FIFO_FULL is set and packets_dropped counts it
//   (the datasheet's stream-to-FIFO mode; PX4 treats FIFO_FULL as "flush").
//
// Time moves only by setTime(); the caller sets it before transfers and samples. Pure: no
// clock reads, no allocation, no locks (the emulator serialises all calls).
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "spi/SpiBus.hpp"
#include "spi/icm42688/Registers.hpp"

namespace qrecover::emu {

struct Icm42688ModelCounters {
  std::uint64_t transfers = 0;           ///< transfer() calls, failed ones included
  std::uint64_t bytes = 0;               ///< bytes clocked (tx.size() summed)
  std::uint64_t failed_transfers = 0;    ///< transfers failed by fault injection
  std::uint64_t resets = 0;              ///< soft resets (DEVICE_CONFIG bit 0)
  std::uint64_t samples_pushed = 0;      ///< pushSample() calls taken (sensors on, not in reset)
  std::uint64_t samples_ignored = 0;     ///< pushSample() calls while off or in reset
  std::uint64_t packets_written = 0;     ///< records appended to the FIFO
  std::uint64_t packets_dropped = 0;     ///< oldest records dropped because the FIFO was full
  std::uint64_t flushes = 0;             ///< FIFO flushes (SIGNAL_PATH_RESET bit 1)
  std::uint64_t packets_flushed = 0;     ///< whole records discarded by flushes
  std::uint64_t transfers_in_reset = 0;  ///< transfers during the 1 ms of a soft reset
};

class Icm42688Model final : public spi::SpiBus {
 public:
  /// As after power-on: reset values, sensors off, RESET_DONE set, time 0.
  Icm42688Model() noexcept;

  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override;

  /// Moves the model's time [ns, the caller's clock; never backwards]. Completes a soft reset
  /// 1 ms after it was issued.
  void setTime(std::int64_t now_ns) noexcept;

  /// The sensor took a sample, in its own axes: specific force [m/s^2], rates [rad/s],
  /// die temperature [degC]. Converted at the configured full scales (saturating at +-32767),
  /// written to the data registers and, in stream mode with accel and gyro in FIFO_CONFIG1 and
  /// both sensors on, appended as a packet-3 record stamped with the microseconds since the
  /// reset (16 bits, wrapping). Sets DATA_RDY. Ignored while the sensors are off or in reset.
  void pushSample(const std::array<double, 3>& accel_m_s2, const std::array<double, 3>& gyro_rad_s,
                  double temperature_c) noexcept;

  /// The ODR the registers ask for [Hz]: the gyro's while it is on, else the accelerometer's;
  /// 0 while both are off or during a reset. The emulator runs its sample clock at this rate.
  int sampleRateHz() const noexcept;

  // --- Fault injection ----------------------------------------------------------------------
  /// WHO_AM_I reads `value` (0x47 = healthy). Survives resets.
  void setWhoAmI(std::uint8_t value) noexcept { who_am_i_ = value; }
  /// While on, every new sample repeats the raw values of the last one (a stuck sensor).
  void setFrozen(bool frozen) noexcept { frozen_ = frozen; }
  /// The next `count` records get a corrupted header (accel bit cleared: 0x28).
  void corruptNextHeaders(int count) noexcept { corrupt_headers_ = count; }
  /// The next `count` transfers return false (the CUSE server turns that into EIO).
  void failNextTransfers(int count) noexcept { fail_transfers_ = count; }
  /// Sets INT_STATUS.FIFO_FULL as if the FIFO had just overflowed (contents untouched).
  void forceOverflow() noexcept;
  /// The next `count` samples read full scale (+-32767) on every axis of both sensors, the sign
  /// alternating from sample to sample: a vibration far beyond the range (a broken propeller, a
  /// loose mount), so that the saturated readings average out instead of tilting the estimate.
  void clipNextSamples(int count) noexcept { clip_samples_ = count; }
  /// The next `count` samples read -32768 on every axis (the sensor's invalid-sample marker).
  void invalidateNextSamples(int count) noexcept { invalid_samples_ = count; }

  // --- Inspection and pokes (tests, scenarios) ---------------------------------------------
  /// A register's stored value, without read side effects.
  std::uint8_t peekRegister(std::size_t bank, std::uint8_t address) const noexcept;
  /// Changes a stored register behind the driver's back, without write side effects.
  void pokeRegister(std::size_t bank, std::uint8_t address, std::uint8_t value) noexcept;
  std::size_t fifoCountBytes() const noexcept { return fifo_count_; }
  bool inReset() const noexcept { return in_reset_; }
  const Icm42688ModelCounters& counters() const noexcept { return counters_; }

 private:
  using Bank = std::array<std::uint8_t, spi::icm42688::kBankSize>;

  void applyResetValues() noexcept;
  std::uint8_t readRegister(std::uint8_t address) noexcept;
  void writeRegister(std::uint8_t address, std::uint8_t value) noexcept;
  std::uint8_t popFifoByte() noexcept;
  void flushFifo() noexcept;
  void appendPacket(std::span<const std::uint8_t, spi::icm42688::kPacket3Bytes> bytes) noexcept;
  std::uint16_t fifoCountValue() const noexcept;
  void updateWatermarkFlag() noexcept;
  bool gyroOn() const noexcept;
  bool accelOn() const noexcept;
  Bank& bank0() noexcept { return banks_[0]; }
  const Bank& bank0() const noexcept { return banks_[0]; }

  std::array<Bank, spi::icm42688::kBankCount> banks_{};
  std::size_t bank_ = 0;  ///< REG_BANK_SEL

  std::array<std::uint8_t, spi::icm42688::kFifoSizeBytes> fifo_{};
  std::size_t fifo_head_ = 0;        ///< index of the oldest byte
  std::size_t fifo_count_ = 0;       ///< bytes held
  std::uint16_t latched_count_ = 0;  ///< FIFO count latched by reading FIFO_COUNTH

  std::int64_t now_ns_ = 0;
  bool in_reset_ = false;
  std::int64_t reset_done_ns_ = 0;      ///< when the pending reset completes [ns]
  std::int64_t timestamp_base_ns_ = 0;  ///< the timestamp counter's zero [ns]

  std::array<std::int16_t, 3> last_accel_{};
  std::array<std::int16_t, 3> last_gyro_{};
  bool has_last_ = false;

  std::uint8_t who_am_i_ = spi::icm42688::kWhoAmIValue;
  bool frozen_ = false;
  int corrupt_headers_ = 0;
  int fail_transfers_ = 0;
  int clip_samples_ = 0;
  bool clip_positive_ = true;  ///< the sign of the next clipped sample
  int invalid_samples_ = 0;

  Icm42688ModelCounters counters_;
};

}  // namespace qrecover::emu
