#pragma once
// The Linux backend of SpiBus: one spidev character device (/dev/spidevB.C), on the vehicle and,
// served by the emulator's CUSE device (tools/emulator/imu/CuseSpidev.hpp), in every
// hardware-in-the-loop test, so that the daemon has one SPI code path.
//
// open() sets the mode, 8 bits per word and the clock once, reads each back and refuses a device
// where they do not stick. transfer() runs in the SCHED_FIFO loop: it is one
// ioctl(SPI_IOC_MESSAGE(1)) (full duplex, one chip-select assertion) and nothing else; it
// allocates nothing and retries only on EINTR.
#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "spi/SpiBus.hpp"

namespace qrecover::spi {

/// What the bus did since it was opened. Written by the loop thread only.
struct SpidevCounters {
  /// transfer() calls, failed ones included.
  std::uint64_t transfers = 0;
  /// transfer() calls that returned false.
  std::uint64_t errors = 0;
  /// The errno of the last failure (EINVAL for a tx/rx size mismatch); 0 until one happens.
  int last_errno = 0;
};

class SpidevBus final : public SpiBus {
 public:
  /// Opens `device` (e.g. "/dev/spidev0.0") read-write, sets SPI mode `mode` (0 to 3: CPOL is
  /// bit 1, CPHA bit 0), 8 bits per word and the clock `speed_hz` [Hz, > 0], and reads all three
  /// back. Fails when the device cannot be opened, an ioctl fails or a value reads back different,
  /// and then writes to `*error` (if given) the device, the setting and the errno text.
  [[nodiscard]] static std::optional<SpidevBus> open(const std::string& device, int mode,
                                                     std::uint32_t speed_hz,
                                                     std::string* error = nullptr);

  ~SpidevBus() override;
  SpidevBus(SpidevBus&& other) noexcept;
  SpidevBus& operator=(SpidevBus&& other) noexcept;
  SpidevBus(const SpidevBus&) = delete;
  SpidevBus& operator=(const SpidevBus&) = delete;

  /// One full-duplex transfer of tx.size() == rx.size() bytes under one chip-select assertion,
  /// at speedHz() and 8 bits per word. False on a size mismatch (EINVAL) or when the ioctl fails;
  /// both are counted.
  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override;

  [[nodiscard]] const SpidevCounters& counters() const noexcept { return counters_; }
  /// The device's file descriptor (-1 once moved from).
  [[nodiscard]] int fd() const noexcept { return fd_; }
  /// The SPI mode read back at open (0 to 3).
  [[nodiscard]] int mode() const noexcept { return mode_; }
  /// The clock read back at open [Hz].
  [[nodiscard]] std::uint32_t speedHz() const noexcept { return speed_hz_; }

 private:
  SpidevBus(int fd, int mode, std::uint32_t speed_hz) noexcept
      : fd_(fd), mode_(mode), speed_hz_(speed_hz) {}

  int fd_ = -1;
  int mode_ = 0;
  std::uint32_t speed_hz_ = 0;
  SpidevCounters counters_{};
};

}  // namespace qrecover::spi
