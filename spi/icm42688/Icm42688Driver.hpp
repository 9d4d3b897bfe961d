#pragma once
// The daemon's ICM-42688-P driver over any spi::SpiBus: PX4's icm42688p sequence (REFERENCE.md
// section 4) as a non-blocking state machine polled once per loop cycle with the time passed
// in. It never sleeps: every wait is a deadline checked by later polls.
//
// Bring-up (states):
//   kReset       REG_BANK_SEL = 0, DEVICE_CONFIG = SOFT_RESET
//   kWaitReset   after >= 1 ms: WHO_AM_I must be 0x47 (else kWrongDevice), DEVICE_CONFIG back
//                to 0 and INT_STATUS.RESET_DONE set (re-read each poll, 1 s timeout), then
//                PWR_MGMT0 = 0x0F (gyro and accel low-noise)
//   kWrongDevice nothing for 1 s, then kReset again
//   kPowerUp     nothing for 30 ms (gyro start-up time; the datasheet forbids register writes
//                for 200 us after leaving OFF)
//   kConfigure   INTF_CONFIG0, GYRO_CONFIG0 (+-2000 dps, ODR), ACCEL_CONFIG0 (+-16 g, ODR),
//                FIFO_CONFIG1 (accel + gyro + temp = packet 3), FIFO_CONFIG2/3 (watermark),
//                FIFO_CONFIG (stream); every register (and PWR_MGMT0) read back; FIFO flush
//   kRunning     one burst per poll (below)
//
// Running: each poll() makes ONE transfer from INT_STATUS|0x80: INT_STATUS, FIFO_COUNTH/L and
// max_packets records (max_packets = 2 x the records expected per poll + 2, at most the FIFO),
// plus the records the previous burst left behind, so a loop that fell behind catches up in a
// cycle or two. The count says how many records are real (the rest read 0xFF). A flush or the
// 100 ms configuration check add one short transfer to that cycle.
//
// Faults and their reactions (a "failure" counts toward failure_limit; a success takes one back):
// clang-format off
//   fault                                  counter(s)                       reaction
//   SpiBus::transfer returns false         transfer_errors                  failure; no samples this cycle
//   WHO_AM_I != 0x47                       wrong_who_am_i                   never runs; soft reset every 1 s
//   RESET_DONE not seen within 1 s         reset_timeouts                   soft reset again
//   config read-back differs               config_mismatches                soft reset (kConfigMismatch)
//   periodic check (1 reg / 100 ms) differs config_mismatches               soft reset (kConfigCheck)
//   FIFO_FULL or count > 2048              fifo_overflows,                  FIFO flush, its content lost and
//                                          overflow_samples_discarded       counted; failure
//   count not a whole number of records    bad_counts                       FIFO flush; failure
//   more records than the burst holds      burst_limit_hits                 oldest read; the rest next poll
//   FIFO empty (count 0)                   empty_reads                      failure (normal now and then:
//                                                                           the IMU and loop clocks beat)
//   bad record header                      bad_headers                      records before it returned, the
//                                                                           rest dropped; FIFO flush; failure
//   an axis = -32768 (invalid sample)      invalid_samples                  that sample dropped
//   raw accel+gyro bitwise identical for   frozen                           soft reset (kFrozen); the
//     frozen_sample_limit samples                                           triggering sample dropped
//   more than failure_limit failures       failure_resets                   soft reset (kTooManyFailures)
//   an axis at +-32767 (end of range)      accel_/gyro_clipped_samples      returned, clipped flag set
//   FIFO timestamp step > 1.5 ODR periods  timestamp_gaps                   none (records lost in the chip)
//   out span too small                     samples_no_room                  the extra samples dropped
// clang-format on
//
// Timestamps: the newest record in the FIFO was sampled within the last ODR period, so it is
// stamped at the read time and the older ones one nominal ODR period apart before it (error in
// [0, 1 period) late, as PX4 does). A stamp is never at or before the previous sample's: after
// a 2-record cycle following a 1-record cycle the older record is moved to 1 ns after the last
// one. The FIFO's own 16-bit microsecond stamp (wraps every 65.5 ms, on the IMU's clock) is
// used only to detect gaps; it is not tied to the loop clock.
//
// Real-time safe: no allocation, no locks, no clock reads, no system calls beyond the bus's.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

#include "spi/SpiBus.hpp"
#include "spi/icm42688/FifoPacket.hpp"
#include "spi/icm42688/Registers.hpp"

namespace qrecover::spi {

/// One IMU sample in the sensor's own axes, in SI units.
struct Icm42688Sample {
  std::int64_t time_ns = 0;                 ///< when it was sampled, on the caller's clock [ns]
  std::array<float, 3> accel_m_s2{};        ///< specific force, sensor axes [m/s^2], +-16 g range
  std::array<float, 3> gyro_rad_s{};        ///< rates, sensor axes [rad/s], +-2000 deg/s range
  float temperature_c = 0.0F;               ///< die temperature [degC]
  bool accel_clipped = false;               ///< an accel axis read +-32767 (end of range)
  bool gyro_clipped = false;                ///< a gyro axis read +-32767 (end of range)
  std::array<std::int16_t, 3> accel_raw{};  ///< the FIFO's counts, sensor axes (2048 LSB/g)
  std::array<std::int16_t, 3> gyro_raw{};   ///< the FIFO's counts, sensor axes (16.4 LSB/(deg/s))
};

/// A sample from the FIFO's raw counts, scaled as the driver configures the sensor (+-16 g,
/// +-2000 deg/s), clipping flagged, temperature 0: what the driver delivers, and what
/// qrecover-replay rebuilds from a recording's raw samples, bit for bit.
Icm42688Sample icm42688SampleFromRaw(std::int64_t time_ns, const std::array<std::int16_t, 3>& accel,
                                     const std::array<std::int16_t, 3>& gyro) noexcept;

struct Icm42688DriverConfig {
  /// Output data rate of gyro and accel [Hz]: 1000, 2000, 4000 or 8000 (others: 1000).
  int odr_hz = 1000;
  /// The period poll() is called at [ns], > 0: sizes the burst.
  std::int64_t poll_period_ns = 1'000'000;
  /// Consecutive bitwise-identical raw samples taken as a stuck sensor [samples], >= 2.
  int frozen_sample_limit = 50;
  /// More failures than this (each success takes one back) reset the sensor [count].
  int failure_limit = 10;
  /// One configuration register is re-read this often [ns].
  std::int64_t config_check_period_ns = 100'000'000;
};

enum class Icm42688State : std::uint8_t {
  kReset,        ///< about to issue the soft reset
  kWaitReset,    ///< soft reset issued: waiting 1 ms, then for WHO_AM_I and RESET_DONE
  kWrongDevice,  ///< WHO_AM_I was wrong: waiting 1 s before the next reset
  kPowerUp,      ///< PWR_MGMT0 written: waiting 30 ms for the gyro to start
  kConfigure,    ///< writing and reading back the configuration
  kRunning,      ///< reading the FIFO every poll
};

/// Why the driver last reset the sensor.
enum class Icm42688ResetReason : std::uint8_t {
  kStartup,          ///< the first bring-up
  kWrongWhoAmI,      ///< the retry after a wrong WHO_AM_I
  kResetTimeout,     ///< RESET_DONE not seen within 1 s
  kConfigMismatch,   ///< read-back after configuring differed
  kConfigCheck,      ///< the periodic re-check found a register changed
  kFrozen,           ///< stuck sensor
  kTooManyFailures,  ///< more than failure_limit failures
};

struct Icm42688Counters {
  std::uint64_t transfer_errors = 0;
  std::uint64_t wrong_who_am_i = 0;
  std::uint64_t resets = 0;  ///< soft resets issued (the first included)
  std::uint64_t reset_timeouts = 0;
  std::uint64_t config_mismatches = 0;  ///< read-back and periodic check mismatches
  std::uint64_t config_checks = 0;      ///< periodic checks that matched
  std::uint64_t fifo_overflows = 0;
  std::uint64_t overflow_samples_discarded = 0;  ///< records in the FIFO at an overflow flush
  std::uint64_t fifo_flushes = 0;
  std::uint64_t bad_headers = 0;
  std::uint64_t bad_counts = 0;
  std::uint64_t invalid_samples = 0;
  std::uint64_t reads = 0;  ///< running-state bursts that succeeded
  std::uint64_t empty_reads = 0;
  std::uint64_t burst_limit_hits = 0;
  std::uint64_t samples = 0;  ///< samples returned
  std::uint64_t samples_no_room = 0;
  std::uint64_t frozen = 0;
  std::uint64_t failure_resets = 0;
  std::uint64_t accel_clipped_samples = 0;
  std::uint64_t gyro_clipped_samples = 0;
  std::uint64_t timestamp_gaps = 0;
};

class Icm42688Driver {
 public:
  /// Most records one burst reads (the whole FIFO), and so most samples one poll returns.
  static constexpr std::size_t kMaxSamplesPerPoll = icm42688::kFifoCapacityPackets;

  /// Keeps a reference to `bus` (must outlive the driver). Starts in kReset.
  Icm42688Driver(SpiBus& bus, const Icm42688DriverConfig& config) noexcept;

  /// One step at `now_ns` [ns, the caller's monotonic clock]: advances the bring-up or reads
  /// the FIFO. Writes the samples read into `out` (oldest first) and returns how many (at most
  /// out.size(); kMaxSamplesPerPoll always suffices).
  std::size_t poll(std::int64_t now_ns, std::span<Icm42688Sample> out) noexcept;

  Icm42688State state() const noexcept { return state_; }
  bool running() const noexcept { return state_ == Icm42688State::kRunning; }
  const Icm42688Counters& counters() const noexcept { return counters_; }
  /// Why the last soft reset was issued (kStartup until another one).
  Icm42688ResetReason lastResetReason() const noexcept { return reset_reason_; }
  /// The last WHO_AM_I value read (0 before any).
  std::uint8_t lastWhoAmI() const noexcept { return last_who_am_i_; }
  /// Records one burst reads [records].
  std::size_t maxPacketsPerBurst() const noexcept { return max_packets_; }
  /// The ODR period [ns].
  std::int64_t samplePeriodNs() const noexcept { return period_ns_; }

 private:
  struct ConfigRegister {
    std::uint8_t address;
    std::uint8_t value;
  };
  static constexpr std::size_t kConfigRegisterCount = 8;

  bool writeRegister(std::uint8_t address, std::uint8_t value) noexcept;
  bool readRegister(std::uint8_t address, std::uint8_t& value) noexcept;
  void startReset(std::int64_t now_ns, Icm42688ResetReason reason) noexcept;
  void fail() noexcept;
  void succeed() noexcept;
  bool flushFifo() noexcept;
  void stepReset(std::int64_t now_ns) noexcept;
  void stepWaitReset(std::int64_t now_ns) noexcept;
  void stepConfigure(std::int64_t now_ns) noexcept;
  std::size_t stepRunning(std::int64_t now_ns, std::span<Icm42688Sample> out) noexcept;
  // stepRunning's parts: the burst read, its FIFO count, its records, one record's sample.
  std::size_t takeBurst(std::int64_t now_ns, std::size_t burst_packets,
                        std::span<Icm42688Sample> out) noexcept;
  bool fifoCountUsable(std::uint8_t int_status, std::size_t count) noexcept;
  bool takeRecords(std::int64_t now_ns, std::size_t in_fifo, std::size_t records,
                   std::span<Icm42688Sample> out, std::size_t& produced) noexcept;
  void noteTimestampGap(std::uint16_t timestamp_us) noexcept;
  bool frozen(const icm42688::FifoPacket3& p) noexcept;
  std::int64_t stampSample(std::int64_t now_ns, std::size_t newer_records) noexcept;
  void emitSample(std::int64_t t_ns, const icm42688::FifoPacket3& p, std::span<Icm42688Sample> out,
                  std::size_t& produced) noexcept;
  void checkOneRegister(std::int64_t now_ns) noexcept;

  SpiBus& bus_;
  Icm42688DriverConfig config_;
  std::int64_t period_ns_ = 1'000'000;
  std::size_t max_packets_ = 4;
  std::size_t burst_bytes_ = 0;      ///< 1 address + 3 status/count + max_packets_ records
  std::size_t backlog_packets_ = 0;  ///< records the last burst left in the FIFO
  std::array<ConfigRegister, kConfigRegisterCount> config_registers_{};

  Icm42688State state_ = Icm42688State::kReset;
  Icm42688ResetReason reset_reason_ = Icm42688ResetReason::kStartup;
  std::int64_t state_since_ns_ = 0;  ///< when the current wait started [ns]
  std::int64_t reset_issued_ns_ = 0;
  std::int64_t last_config_check_ns_ = 0;
  std::size_t next_checked_register_ = 0;
  int failures_ = 0;
  std::uint8_t last_who_am_i_ = 0;

  bool have_last_sample_ = false;
  std::int64_t last_sample_ns_ = 0;
  std::uint16_t last_fifo_timestamp_us_ = 0;
  bool fifo_stamp_valid_ = false;
  std::array<std::int16_t, 6> last_raw_{};
  int identical_run_ = 0;  ///< samples in the current run of identical raw values

  Icm42688Counters counters_;

  std::array<std::uint8_t, 4 + icm42688::kFifoSizeBytes> tx_{};
  std::array<std::uint8_t, 4 + icm42688::kFifoSizeBytes> rx_{};
};

const char* toString(Icm42688State state) noexcept;
const char* toString(Icm42688ResetReason reason) noexcept;

}  // namespace qrecover::spi
