#include "tools/emulator/imu/Icm42688Model.hpp"

#include <cmath>
#include <numbers>

#include "spi/icm42688/FifoPacket.hpp"

namespace qrecover::emu {

namespace icm = spi::icm42688;

namespace {

constexpr std::int64_t kResetDuration_ns = 1'000'000;  // datasheet: registers usable after 1 ms

/// Rounds to the nearest LSB and saturates at +-32767: a sensor beyond its range reads the end
/// of the range, never the invalid marker -32768.
std::int16_t toRaw(double value, double lsb_per_unit) noexcept {
  const double raw = std::round(value * lsb_per_unit);
  constexpr double kMax = icm::kFullScaleRaw;
  if (!(raw < kMax)) {  // also NaN
    return raw > 0.0 || std::isnan(raw) ? icm::kFullScaleRaw : static_cast<std::int16_t>(-kMax);
  }
  if (raw < -kMax) {
    return static_cast<std::int16_t>(-kMax);
  }
  return static_cast<std::int16_t>(raw);
}

std::int8_t toFifoTemp(double temperature_c) noexcept {
  const double raw = std::round((temperature_c - icm::kTempOffsetDegC) * icm::kFifoTempLsbPerDegC);
  if (raw > 127.0) {
    return 127;
  }
  if (raw < -127.0) {
    return -127;
  }
  return static_cast<std::int8_t>(raw);
}

}  // namespace

Icm42688Model::Icm42688Model() noexcept {
  applyResetValues();
  bank0()[icm::reg::kIntStatus] = icm::bit::kResetDone;
}

void Icm42688Model::applyResetValues() noexcept {
  for (Bank& b : banks_) {
    b.fill(0);
  }
  Bank& b0 = bank0();
  b0[icm::reg::kIntfConfig0] = icm::reset_value::kIntfConfig0;
  b0[icm::reg::kGyroConfig0] = icm::reset_value::kGyroConfig0;
  b0[icm::reg::kAccelConfig0] = icm::reset_value::kAccelConfig0;
  b0[icm::reg::kGyroAccelConfig0] = icm::reset_value::kGyroAccelConfig0;
  b0[icm::reg::kIntSource0] = icm::reset_value::kIntSource0;
  // The data registers read the invalid marker until the first sample.
  for (std::uint8_t a = icm::reg::kTempData1; a < icm::reg::kTmstFsyncH; a += 2) {
    b0[a] = 0x80;
  }
  bank_ = 0;
  fifo_head_ = 0;
  fifo_count_ = 0;
  latched_count_ = 0;
  last_accel_ = {};
  last_gyro_ = {};
  has_last_ = false;
}

void Icm42688Model::setTime(std::int64_t now_ns) noexcept {
  now_ns_ = now_ns;
  if (in_reset_ && now_ns_ >= reset_done_ns_) {
    in_reset_ = false;
    timestamp_base_ns_ = reset_done_ns_;
    bank0()[icm::reg::kIntStatus] |= icm::bit::kResetDone;
  }
}

bool Icm42688Model::gyroOn() const noexcept {
  return (bank0()[icm::reg::kPwrMgmt0] & icm::bit::kGyroModeMask) != 0;
}

bool Icm42688Model::accelOn() const noexcept {
  return (bank0()[icm::reg::kPwrMgmt0] & icm::bit::kAccelModeMask) != 0;
}

int Icm42688Model::sampleRateHz() const noexcept {
  if (in_reset_) {
    return 0;
  }
  if (gyroOn()) {
    return icm::odrHz(bank0()[icm::reg::kGyroConfig0]);
  }
  if (accelOn()) {
    return icm::odrHz(bank0()[icm::reg::kAccelConfig0]);
  }
  return 0;
}

void Icm42688Model::forceOverflow() noexcept {
  bank0()[icm::reg::kIntStatus] |= icm::bit::kFifoFull;
}

std::uint8_t Icm42688Model::peekRegister(std::size_t bank, std::uint8_t address) const noexcept {
  if (bank >= banks_.size()) {
    return 0;
  }
  return banks_[bank][address & icm::kAddressMask];
}

void Icm42688Model::pokeRegister(std::size_t bank, std::uint8_t address,
                                 std::uint8_t value) noexcept {
  if (bank < banks_.size()) {
    banks_[bank][address & icm::kAddressMask] = value;
  }
}

bool Icm42688Model::transfer(std::span<const std::uint8_t> tx,
                             std::span<std::uint8_t> rx) noexcept {
  ++counters_.transfers;
  counters_.bytes += tx.size();
  if (tx.size() != rx.size()) {
    return false;
  }
  if (fail_transfers_ > 0) {
    --fail_transfers_;
    ++counters_.failed_transfers;
    return false;
  }
  if (tx.empty()) {
    return true;
  }
  rx[0] = 0;
  if (in_reset_) {
    // The serial interface is unusable for 1 ms after a soft reset: nothing answers.
    ++counters_.transfers_in_reset;
    for (std::size_t i = 1; i < rx.size(); ++i) {
      rx[i] = 0;
    }
    return true;
  }
  const bool read = (tx[0] & icm::kReadFlag) != 0;
  auto address = static_cast<std::uint8_t>(tx[0] & icm::kAddressMask);
  for (std::size_t i = 1; i < tx.size(); ++i) {
    if (read) {
      rx[i] = readRegister(address);
    } else {
      rx[i] = 0;
      writeRegister(address, tx[i]);
      if (in_reset_) {
        // A soft reset takes effect at once: the rest of the message is lost.
        for (std::size_t j = i + 1; j < rx.size(); ++j) {
          rx[j] = 0;
        }
        return true;
      }
    }
    // FIFO_DATA does not advance the address, so that one burst drains the FIFO (bank 0).
    if (!(bank_ == 0 && read && address == icm::reg::kFifoData)) {
      address = static_cast<std::uint8_t>((address + 1U) & icm::kAddressMask);
    }
  }
  return true;
}

std::uint16_t Icm42688Model::fifoCountValue() const noexcept {
  const bool records = (bank0()[icm::reg::kIntfConfig0] & icm::bit::kFifoCountRec) != 0;
  return static_cast<std::uint16_t>(records ? fifo_count_ / icm::kPacket3Bytes : fifo_count_);
}

std::uint8_t Icm42688Model::readRegister(std::uint8_t address) noexcept {
  if (address == icm::reg::kRegBankSel) {
    return static_cast<std::uint8_t>(bank_);
  }
  if (bank_ != 0) {
    return bank_ < banks_.size() ? banks_[bank_][address] : 0;
  }
  Bank& b0 = bank0();
  const bool count_big_endian = (b0[icm::reg::kIntfConfig0] & icm::bit::kFifoCountEndian) != 0;
  switch (address) {
    case icm::reg::kIntStatus: {
      const std::uint8_t v = b0[address];
      b0[address] = 0;  // clear on read
      return v;
    }
    case icm::reg::kFifoCountH:
      // Reading FIFO_COUNTH latches both bytes (datasheet), so a burst sees one count.
      latched_count_ = fifoCountValue();
      return static_cast<std::uint8_t>(count_big_endian ? latched_count_ >> 8U
                                                        : latched_count_ & 0xFFU);
    case icm::reg::kFifoCountL:
      return static_cast<std::uint8_t>(count_big_endian ? latched_count_ & 0xFFU
                                                        : latched_count_ >> 8U);
    case icm::reg::kFifoData:
      return popFifoByte();
    case icm::reg::kWhoAmI:
      return who_am_i_;
    default:
      return b0[address];
  }
}

void Icm42688Model::writeRegister(std::uint8_t address, std::uint8_t value) noexcept {
  if (address == icm::reg::kRegBankSel) {
    bank_ = value & icm::bit::kBankSelMask;
    return;
  }
  if (bank_ != 0) {
    if (bank_ < banks_.size()) {
      banks_[bank_][address] = value;
    }
    return;
  }
  Bank& b0 = bank0();
  switch (address) {
    case icm::reg::kDeviceConfig:
      if ((value & icm::bit::kSoftResetConfig) != 0) {
        ++counters_.resets;
        applyResetValues();
        in_reset_ = true;
        reset_done_ns_ = now_ns_ + kResetDuration_ns;
        return;
      }
      b0[address] = value;
      return;
    case icm::reg::kSignalPathReset:
      if ((value & icm::bit::kFifoFlush) != 0) {
        flushFifo();
      }
      return;  // self-clearing strobes
    case icm::reg::kFifoConfig:
      b0[address] = value;
      if ((value & icm::bit::kFifoModeMask) == icm::bit::kFifoModeBypass) {
        fifo_head_ = 0;  // the FIFO is not used in bypass mode
        fifo_count_ = 0;
      }
      return;
    case icm::reg::kTempData1:
    case icm::reg::kTempData0:
    case icm::reg::kIntStatus:
    case icm::reg::kFifoCountH:
    case icm::reg::kFifoCountL:
    case icm::reg::kFifoData:
    case icm::reg::kWhoAmI:
      return;  // read-only
    default:
      if (address >= icm::reg::kAccelDataX1 && address <= icm::reg::kTmstFsyncL) {
        return;  // data registers are read-only
      }
      b0[address] = value;
      return;
  }
}

std::uint8_t Icm42688Model::popFifoByte() noexcept {
  if (fifo_count_ == 0) {
    return 0xFF;
  }
  const std::uint8_t v = fifo_[fifo_head_];
  fifo_head_ = (fifo_head_ + 1) % fifo_.size();
  --fifo_count_;
  return v;
}

void Icm42688Model::flushFifo() noexcept {
  ++counters_.flushes;
  counters_.packets_flushed += fifo_count_ / icm::kPacket3Bytes;
  fifo_head_ = 0;
  fifo_count_ = 0;
}

void Icm42688Model::appendPacket(std::span<const std::uint8_t, icm::kPacket3Bytes> bytes) noexcept {
  if (fifo_count_ + bytes.size() > fifo_.size()) {
    // Stream mode keeps the newest data: drop the oldest record whole.
    const std::size_t drop = fifo_count_ < icm::kPacket3Bytes ? fifo_count_ : icm::kPacket3Bytes;
    fifo_head_ = (fifo_head_ + drop) % fifo_.size();
    fifo_count_ -= drop;
    ++counters_.packets_dropped;
    bank0()[icm::reg::kIntStatus] |= icm::bit::kFifoFull;
  }
  std::size_t tail = (fifo_head_ + fifo_count_) % fifo_.size();
  for (const std::uint8_t b : bytes) {
    fifo_[tail] = b;
    tail = (tail + 1) % fifo_.size();
  }
  fifo_count_ += bytes.size();
  ++counters_.packets_written;
}

void Icm42688Model::updateWatermarkFlag() noexcept {
  const Bank& b0 = bank0();
  const std::size_t watermark =
      static_cast<std::size_t>(b0[icm::reg::kFifoConfig2]) |
      (static_cast<std::size_t>(b0[icm::reg::kFifoConfig3] & 0x0FU) << 8U);
  if (watermark > 0 && fifoCountValue() >= watermark) {
    bank0()[icm::reg::kIntStatus] |= icm::bit::kFifoThs;
  }
}

void Icm42688Model::pushSample(const std::array<double, 3>& accel_m_s2,
                               const std::array<double, 3>& gyro_rad_s,
                               double temperature_c) noexcept {
  if (in_reset_ || (!gyroOn() && !accelOn())) {
    ++counters_.samples_ignored;
    return;
  }
  ++counters_.samples_pushed;
  Bank& b0 = bank0();
  const auto accel_fs =
      static_cast<std::uint8_t>(b0[icm::reg::kAccelConfig0] >> icm::bit::kFsSelShift);
  const auto gyro_fs =
      static_cast<std::uint8_t>(b0[icm::reg::kGyroConfig0] >> icm::bit::kFsSelShift);
  const double accel_lsb_per_m_s2 = icm::accelLsbPerG(accel_fs) / icm::kStandardGravity;
  const double gyro_lsb_per_rad_s = icm::gyroLsbPerDps(gyro_fs) * 180.0 / std::numbers::pi;

  std::array<std::int16_t, 3> accel{};
  std::array<std::int16_t, 3> gyro{};
  if (frozen_ && has_last_) {
    accel = last_accel_;
    gyro = last_gyro_;
  } else {
    for (std::size_t i = 0; i < 3; ++i) {
      accel[i] = accelOn() ? toRaw(accel_m_s2[i], accel_lsb_per_m_s2) : icm::kInvalidSample;
      gyro[i] = gyroOn() ? toRaw(gyro_rad_s[i], gyro_lsb_per_rad_s) : icm::kInvalidSample;
    }
  }
  if (clip_samples_ > 0) {
    --clip_samples_;
    const std::int16_t full_scale = clip_positive_ ? std::int16_t{32767} : std::int16_t{-32767};
    clip_positive_ = !clip_positive_;
    accel.fill(full_scale);
    gyro.fill(full_scale);
  } else if (invalid_samples_ > 0) {
    --invalid_samples_;
    accel.fill(icm::kInvalidSample);
    gyro.fill(icm::kInvalidSample);
  }
  last_accel_ = accel;
  last_gyro_ = gyro;
  has_last_ = true;

  // Data registers, in the configured data endianness.
  const bool big_endian = (b0[icm::reg::kIntfConfig0] & icm::bit::kSensorDataEndian) != 0;
  auto put16 = [&](std::uint8_t address, std::int16_t v) {
    const auto u = static_cast<std::uint16_t>(v);
    const auto hi = static_cast<std::uint8_t>(u >> 8U);
    const auto lo = static_cast<std::uint8_t>(u & 0xFFU);
    b0[address] = big_endian ? hi : lo;
    b0[address + 1U] = big_endian ? lo : hi;
  };
  const double temp_raw =
      std::round((temperature_c - icm::kTempOffsetDegC) * icm::kRegisterTempLsbPerDegC);
  put16(icm::reg::kTempData1, toRaw(temp_raw, 1.0));
  for (std::size_t i = 0; i < 3; ++i) {
    put16(static_cast<std::uint8_t>(icm::reg::kAccelDataX1 + 2 * i), accel[i]);
    put16(static_cast<std::uint8_t>(icm::reg::kGyroDataX1 + 2 * i), gyro[i]);
  }
  b0[icm::reg::kIntStatus] |= icm::bit::kDataRdy;

  const bool stream =
      (b0[icm::reg::kFifoConfig] & icm::bit::kFifoModeMask) == icm::bit::kFifoModeStream;
  constexpr std::uint8_t kPacket3Sources = icm::bit::kFifoAccelEn | icm::bit::kFifoGyroEn;
  const bool packet3 = (b0[icm::reg::kFifoConfig1] & kPacket3Sources) == kPacket3Sources;
  if (!stream || !packet3 || !gyroOn() || !accelOn()) {
    return;
  }
  icm::FifoPacket3 packet;
  packet.accel = accel;
  packet.gyro = gyro;
  packet.temperature = toFifoTemp(temperature_c);
  // The ODR timestamp: microseconds since the reset, 16 bits, wrapping.
  const std::int64_t since_reset_us = (now_ns_ - timestamp_base_ns_) / 1000;
  packet.timestamp_us =
      static_cast<std::uint16_t>(static_cast<std::uint64_t>(since_reset_us) & 0xFFFFU);
  if (corrupt_headers_ > 0) {
    --corrupt_headers_;
    packet.header = static_cast<std::uint8_t>(icm::header::kPacket3 & ~icm::header::kAccel);
  }
  std::array<std::uint8_t, icm::kPacket3Bytes> bytes{};
  icm::encodeFifoPacket3(packet, bytes, big_endian);
  appendPacket(bytes);
  updateWatermarkFlag();
}

}  // namespace qrecover::emu
