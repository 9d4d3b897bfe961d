#include "spi/icm42688/Icm42688Driver.hpp"

#include <algorithm>
#include <numbers>

#include "spi/icm42688/FifoPacket.hpp"

namespace qrecover::spi {

namespace icm = icm42688;

namespace {

constexpr std::int64_t kResetWait_ns = 1'000'000;             // soft reset: 1 ms (datasheet)
constexpr std::int64_t kResetTimeout_ns = 1'000'000'000;      // PX4: give RESET_DONE 1 s
constexpr std::int64_t kWrongDeviceRetry_ns = 1'000'000'000;  // PX4: retry after 1 s
constexpr std::int64_t kPowerUpWait_ns = 30'000'000;          // gyro start-up 30 ms (accel: 10 ms)
constexpr std::size_t kBurstHeaderBytes = 4;                  // address, INT_STATUS, FIFO_COUNTH/L

constexpr float kAccelScale_m_s2 =
    static_cast<float>(icm::kStandardGravity / icm::accelLsbPerG(icm::fs::kAccel16G));
constexpr float kGyroScale_rad_s =
    static_cast<float>(std::numbers::pi / 180.0 / icm::gyroLsbPerDps(icm::fs::kGyro2000Dps));

bool atEndOfRange(const std::array<std::int16_t, 3>& raw) noexcept {
  return std::any_of(raw.begin(), raw.end(), [](std::int16_t v) {
    return v >= icm::kFullScaleRaw || v <= -icm::kFullScaleRaw;
  });
}

}  // namespace

Icm42688Sample icm42688SampleFromRaw(std::int64_t time_ns, const std::array<std::int16_t, 3>& accel,
                                     const std::array<std::int16_t, 3>& gyro) noexcept {
  Icm42688Sample s;
  s.time_ns = time_ns;
  for (std::size_t k = 0; k < 3; ++k) {
    s.accel_m_s2[k] = static_cast<float>(accel[k]) * kAccelScale_m_s2;
    s.gyro_rad_s[k] = static_cast<float>(gyro[k]) * kGyroScale_rad_s;
  }
  s.accel_clipped = atEndOfRange(accel);
  s.gyro_clipped = atEndOfRange(gyro);
  s.accel_raw = accel;
  s.gyro_raw = gyro;
  return s;
}

Icm42688Driver::Icm42688Driver(SpiBus& bus, const Icm42688DriverConfig& config) noexcept
    : bus_(bus), config_(config) {
  std::uint8_t odr_code = icm::odrCode(config_.odr_hz);
  if (odr_code == 0) {
    config_.odr_hz = 1000;
    odr_code = icm::odr::k1kHz;
  }
  if (config_.poll_period_ns <= 0) {
    config_.poll_period_ns = 1'000'000;
  }
  config_.frozen_sample_limit = std::max(config_.frozen_sample_limit, 2);
  period_ns_ = 1'000'000'000 / config_.odr_hz;
  // Records per poll, rounded up; the burst takes twice that plus two for jitter and beat.
  const std::int64_t expected = (config_.poll_period_ns + period_ns_ - 1) / period_ns_;
  max_packets_ = std::min(static_cast<std::size_t>(2 * expected + 2), kMaxSamplesPerPoll);
  burst_bytes_ = kBurstHeaderBytes + max_packets_ * icm::kPacket3Bytes;
  tx_[0] = static_cast<std::uint8_t>(icm::reg::kIntStatus | icm::kReadFlag);

  // Watermark at the records expected per poll (FIFO_THS; informative when polling).
  const std::size_t watermark = static_cast<std::size_t>(expected) * icm::kPacket3Bytes;
  const auto fs_gyro = static_cast<std::uint8_t>(icm::fs::kGyro2000Dps << icm::bit::kFsSelShift);
  const auto fs_accel = static_cast<std::uint8_t>(icm::fs::kAccel16G << icm::bit::kFsSelShift);
  // Written in this order; FIFO_CONFIG (stream mode) last so the FIFO starts configured.
  config_registers_ = {{
      {icm::reg::kIntfConfig0,
       static_cast<std::uint8_t>(icm::reset_value::kIntfConfig0 | icm::bit::kUiSifsDisableI2c)},
      {icm::reg::kGyroConfig0, static_cast<std::uint8_t>(fs_gyro | odr_code)},
      {icm::reg::kAccelConfig0, static_cast<std::uint8_t>(fs_accel | odr_code)},
      {icm::reg::kFifoConfig1,
       static_cast<std::uint8_t>(icm::bit::kFifoTempEn | icm::bit::kFifoGyroEn |
                                 icm::bit::kFifoAccelEn)},
      {icm::reg::kFifoConfig2, static_cast<std::uint8_t>(watermark & 0xFFU)},
      {icm::reg::kFifoConfig3, static_cast<std::uint8_t>((watermark >> 8U) & 0x0FU)},
      {icm::reg::kFifoConfig, icm::bit::kFifoModeStream},
      {icm::reg::kPwrMgmt0, icm::bit::kGyroAccelLowNoise},  // written before; checked only
  }};
}

bool Icm42688Driver::writeRegister(std::uint8_t address, std::uint8_t value) noexcept {
  const std::array<std::uint8_t, 2> tx{address, value};
  std::array<std::uint8_t, 2> rx{};
  if (!bus_.transfer(tx, rx)) {
    ++counters_.transfer_errors;
    return false;
  }
  return true;
}

bool Icm42688Driver::readRegister(std::uint8_t address, std::uint8_t& value) noexcept {
  const std::array<std::uint8_t, 2> tx{static_cast<std::uint8_t>(address | icm::kReadFlag), 0};
  std::array<std::uint8_t, 2> rx{};
  if (!bus_.transfer(tx, rx)) {
    ++counters_.transfer_errors;
    return false;
  }
  value = rx[1];
  return true;
}

void Icm42688Driver::startReset(std::int64_t now_ns, Icm42688ResetReason reason) noexcept {
  state_ = Icm42688State::kReset;
  state_since_ns_ = now_ns;
  reset_reason_ = reason;
}

void Icm42688Driver::fail() noexcept {
  ++failures_;
  if (failures_ > config_.failure_limit && state_ != Icm42688State::kReset) {
    ++counters_.failure_resets;
    startReset(state_since_ns_, Icm42688ResetReason::kTooManyFailures);
  }
}

void Icm42688Driver::succeed() noexcept {
  if (failures_ > 0) {
    --failures_;
  }
}

bool Icm42688Driver::flushFifo() noexcept {
  ++counters_.fifo_flushes;
  fifo_stamp_valid_ = false;  // the next record follows a gap
  if (!writeRegister(icm::reg::kSignalPathReset, icm::bit::kFifoFlush)) {
    fail();
    return false;
  }
  return true;
}

std::size_t Icm42688Driver::poll(std::int64_t now_ns, std::span<Icm42688Sample> out) noexcept {
  switch (state_) {
    case Icm42688State::kReset:
      stepReset(now_ns);
      return 0;
    case Icm42688State::kWaitReset:
      stepWaitReset(now_ns);
      return 0;
    case Icm42688State::kWrongDevice:
      if (now_ns - state_since_ns_ >= kWrongDeviceRetry_ns) {
        startReset(now_ns, Icm42688ResetReason::kWrongWhoAmI);
        stepReset(now_ns);
      }
      return 0;
    case Icm42688State::kPowerUp:
      // No register access while the gyro starts (PX4 waits 30 ms before configuring).
      if (now_ns - state_since_ns_ >= kPowerUpWait_ns) {
        state_ = Icm42688State::kConfigure;
        stepConfigure(now_ns);
      }
      return 0;
    case Icm42688State::kConfigure:
      stepConfigure(now_ns);
      return 0;
    case Icm42688State::kRunning:
      return stepRunning(now_ns, out);
  }
  return 0;
}

void Icm42688Driver::stepReset(std::int64_t now_ns) noexcept {
  // Bank 0 first: a reset of a chip left in another bank would otherwise write elsewhere.
  if (!writeRegister(icm::reg::kRegBankSel, 0) ||
      !writeRegister(icm::reg::kDeviceConfig, icm::bit::kSoftResetConfig)) {
    return;  // counted; tried again next poll
  }
  ++counters_.resets;
  failures_ = 0;
  have_last_sample_ = false;
  fifo_stamp_valid_ = false;
  identical_run_ = 0;
  reset_issued_ns_ = now_ns;
  state_since_ns_ = now_ns;
  state_ = Icm42688State::kWaitReset;
}

void Icm42688Driver::stepWaitReset(std::int64_t now_ns) noexcept {
  if (now_ns - reset_issued_ns_ < kResetWait_ns) {
    return;  // the chip does not answer within 1 ms of a soft reset
  }
  std::uint8_t who_am_i = 0;
  if (!readRegister(icm::reg::kWhoAmI, who_am_i)) {
    return;
  }
  last_who_am_i_ = who_am_i;
  if (who_am_i != icm::kWhoAmIValue) {
    ++counters_.wrong_who_am_i;
    state_ = Icm42688State::kWrongDevice;
    state_since_ns_ = now_ns;
    return;
  }
  std::uint8_t device_config = 0xFF;
  std::uint8_t int_status = 0;
  if (!readRegister(icm::reg::kDeviceConfig, device_config) ||
      !readRegister(icm::reg::kIntStatus, int_status)) {
    return;
  }
  if (device_config == 0 && (int_status & icm::bit::kResetDone) != 0) {
    if (!writeRegister(icm::reg::kPwrMgmt0, icm::bit::kGyroAccelLowNoise)) {
      // RESET_DONE is clear-on-read and now consumed: start over.
      startReset(now_ns, Icm42688ResetReason::kResetTimeout);
      return;
    }
    state_ = Icm42688State::kPowerUp;
    state_since_ns_ = now_ns;
    return;
  }
  if (now_ns - reset_issued_ns_ > kResetTimeout_ns) {
    ++counters_.reset_timeouts;
    startReset(now_ns, Icm42688ResetReason::kResetTimeout);
  }
}

void Icm42688Driver::stepConfigure(std::int64_t now_ns) noexcept {
  for (const ConfigRegister& r : config_registers_) {
    if (r.address == icm::reg::kPwrMgmt0) {
      continue;  // written in kWaitReset
    }
    if (!writeRegister(r.address, r.value)) {
      fail();
      return;  // tried again next poll
    }
  }
  for (const ConfigRegister& r : config_registers_) {
    std::uint8_t value = 0;
    if (!readRegister(r.address, value)) {
      fail();
      return;
    }
    if (value != r.value) {
      ++counters_.config_mismatches;
      startReset(now_ns, Icm42688ResetReason::kConfigMismatch);
      return;
    }
  }
  if (!flushFifo()) {
    return;  // counted; configured again next poll
  }
  state_ = Icm42688State::kRunning;
  state_since_ns_ = now_ns;
  last_config_check_ns_ = now_ns;
  next_checked_register_ = 0;
}

void Icm42688Driver::checkOneRegister(std::int64_t now_ns) noexcept {
  const ConfigRegister& r = config_registers_[next_checked_register_];
  std::uint8_t value = 0;
  if (!readRegister(r.address, value)) {
    fail();
    return;  // checked again next poll
  }
  last_config_check_ns_ = now_ns;
  if (value != r.value) {
    ++counters_.config_mismatches;
    startReset(now_ns, Icm42688ResetReason::kConfigCheck);
    return;
  }
  ++counters_.config_checks;
  next_checked_register_ = (next_checked_register_ + 1) % config_registers_.size();
}

std::size_t Icm42688Driver::stepRunning(std::int64_t now_ns,
                                        std::span<Icm42688Sample> out) noexcept {
  state_since_ns_ = now_ns;
  // The records left behind by the last burst are read on top of this one's share, so a loop
  // that fell behind catches up within a cycle or two instead of letting the FIFO overflow.
  const std::size_t burst_packets = std::min(max_packets_ + backlog_packets_, kMaxSamplesPerPoll);
  backlog_packets_ = 0;
  const std::size_t burst_bytes = kBurstHeaderBytes + burst_packets * icm::kPacket3Bytes;
  std::size_t produced = 0;
  if (bus_.transfer(std::span<const std::uint8_t>(tx_.data(), burst_bytes),
                    std::span<std::uint8_t>(rx_.data(), burst_bytes))) {
    ++counters_.reads;
    produced = takeBurst(now_ns, burst_packets, out);
  } else {
    ++counters_.transfer_errors;
    fail();
  }
  counters_.samples += produced;
  if (state_ == Icm42688State::kRunning &&
      now_ns - last_config_check_ns_ >= config_.config_check_period_ns) {
    checkOneRegister(now_ns);
  }
  return produced;
}

std::size_t Icm42688Driver::takeBurst(std::int64_t now_ns, std::size_t burst_packets,
                                      std::span<Icm42688Sample> out) noexcept {
  const std::uint8_t int_status = rx_[1];
  // INTF_CONFIG0 as configured: count in bytes, big-endian.
  const std::size_t count = (static_cast<std::size_t>(rx_[2]) << 8U) | rx_[3];
  if (!fifoCountUsable(int_status, count)) {
    fail();
    return 0;
  }
  const std::size_t in_fifo = count / icm::kPacket3Bytes;
  if (in_fifo > burst_packets) {
    ++counters_.burst_limit_hits;
    backlog_packets_ = in_fifo - burst_packets;
  }
  std::size_t produced = 0;
  if (takeRecords(now_ns, in_fifo, std::min(in_fifo, burst_packets), out, produced)) {
    succeed();
  } else {
    fail();
  }
  return produced;
}

bool Icm42688Driver::fifoCountUsable(std::uint8_t int_status, std::size_t count) noexcept {
  if ((int_status & icm::bit::kFifoFull) != 0 || count > icm::kFifoSizeBytes) {
    // PX4: an overflowed FIFO is flushed; its whole content is lost.
    ++counters_.fifo_overflows;
    counters_.overflow_samples_discarded +=
        std::min(count, icm::kFifoSizeBytes) / icm::kPacket3Bytes;
    flushFifo();
    return false;
  }
  if (count == 0) {
    ++counters_.empty_reads;
    return false;
  }
  if (count % icm::kPacket3Bytes != 0) {
    ++counters_.bad_counts;
    flushFifo();
    return false;
  }
  return true;
}

bool Icm42688Driver::takeRecords(std::int64_t now_ns, std::size_t in_fifo, std::size_t records,
                                 std::span<Icm42688Sample> out, std::size_t& produced) noexcept {
  for (std::size_t i = 0; i < records && state_ == Icm42688State::kRunning; ++i) {
    const std::span<const std::uint8_t, icm::kPacket3Bytes> bytes(
        rx_.data() + kBurstHeaderBytes + i * icm::kPacket3Bytes, icm::kPacket3Bytes);
    const icm::FifoPacket3 p = icm::decodeFifoPacket3(bytes);
    if (!icm::isValidPacket3Header(p.header)) {
      ++counters_.bad_headers;
      flushFifo();
      return false;
    }
    if (icm::hasInvalidSample(p)) {
      ++counters_.invalid_samples;
      continue;
    }
    noteTimestampGap(p.timestamp_us);
    if (frozen(p)) {
      ++counters_.frozen;
      startReset(now_ns, Icm42688ResetReason::kFrozen);
      return true;
    }
    emitSample(stampSample(now_ns, in_fifo - 1 - i), p, out, produced);
  }
  return true;
}

// Gaps inside the chip: the 16-bit stamp steps by one ODR period (wrap-safe).
void Icm42688Driver::noteTimestampGap(std::uint16_t timestamp_us) noexcept {
  if (fifo_stamp_valid_) {
    const auto step_us = static_cast<std::uint16_t>(timestamp_us - last_fifo_timestamp_us_);
    if (static_cast<std::int64_t>(step_us) * 1000 * 2 > period_ns_ * 3) {
      ++counters_.timestamp_gaps;
    }
  }
  last_fifo_timestamp_us_ = timestamp_us;
  fifo_stamp_valid_ = true;
}

// A stuck sensor: noise always moves the LSBs of a live one.
bool Icm42688Driver::frozen(const icm::FifoPacket3& p) noexcept {
  const std::array<std::int16_t, 6> raw{p.accel[0], p.accel[1], p.accel[2],
                                        p.gyro[0],  p.gyro[1],  p.gyro[2]};
  identical_run_ = (have_last_sample_ && raw == last_raw_) ? identical_run_ + 1 : 1;
  last_raw_ = raw;
  return identical_run_ >= config_.frozen_sample_limit;
}

// The newest record in the FIFO is stamped now; older ones an ODR period apart, and never at or
// before the last sample.
std::int64_t Icm42688Driver::stampSample(std::int64_t now_ns, std::size_t newer_records) noexcept {
  std::int64_t t = now_ns - static_cast<std::int64_t>(newer_records) * period_ns_;
  if (have_last_sample_ && t <= last_sample_ns_) {
    t = last_sample_ns_ + 1;
  }
  have_last_sample_ = true;
  last_sample_ns_ = t;
  return t;
}

void Icm42688Driver::emitSample(std::int64_t t_ns, const icm::FifoPacket3& p,
                                std::span<Icm42688Sample> out, std::size_t& produced) noexcept {
  if (produced == out.size()) {
    ++counters_.samples_no_room;
    return;
  }
  Icm42688Sample& s = out[produced++];
  s = icm42688SampleFromRaw(t_ns, p.accel, p.gyro);
  s.temperature_c = static_cast<float>(
      static_cast<double>(p.temperature) / icm::kFifoTempLsbPerDegC + icm::kTempOffsetDegC);
  counters_.accel_clipped_samples += s.accel_clipped ? 1U : 0U;
  counters_.gyro_clipped_samples += s.gyro_clipped ? 1U : 0U;
}

const char* toString(Icm42688State state) noexcept {
  switch (state) {
    case Icm42688State::kReset:
      return "reset";
    case Icm42688State::kWaitReset:
      return "wait_reset";
    case Icm42688State::kWrongDevice:
      return "wrong_device";
    case Icm42688State::kPowerUp:
      return "power_up";
    case Icm42688State::kConfigure:
      return "configure";
    case Icm42688State::kRunning:
      return "running";
  }
  return "unknown";
}

const char* toString(Icm42688ResetReason reason) noexcept {
  switch (reason) {
    case Icm42688ResetReason::kStartup:
      return "startup";
    case Icm42688ResetReason::kWrongWhoAmI:
      return "wrong_who_am_i";
    case Icm42688ResetReason::kResetTimeout:
      return "reset_timeout";
    case Icm42688ResetReason::kConfigMismatch:
      return "config_mismatch";
    case Icm42688ResetReason::kConfigCheck:
      return "config_check";
    case Icm42688ResetReason::kFrozen:
      return "frozen";
    case Icm42688ResetReason::kTooManyFailures:
      return "too_many_failures";
  }
  return "unknown";
}

}  // namespace qrecover::spi
