#pragma once
// The emulator's SPI bus as a real spidev character device: CUSE (character device in user
// space, cuse.ko + libfuse3) serves any SpiBus, e.g. the ICM-42688-P register model, as
// /dev/<name>, so that the daemon runs its one spidev code path (spi/SpidevBus.hpp) unchanged in
// every hardware-in-the-loop test.
//
// What the device does, like drivers/spi/spidev.c:
//  - SPI_IOC_MESSAGE(n), n = 0 to kMaxTransfersPerMessage: the message is one chip-select
//    assertion unless a transfer other than the last has cs_change set, which ends the assertion
//    after it. Each assertion is one peripheral.transfer() of the transfers' bytes concatenated.
//    tx_buf == 0 clocks out zeros, rx_buf == 0 discards. Returns the message's total length.
//    delay_usecs and word_delay_usecs are accepted and ignored (no bus timing is emulated);
//    bits_per_word must be 0 or 8, tx_nbits and rx_nbits 0 or 1 (EINVAL otherwise). More than
//    kMaxMessageBytes in a message (spidev's default bufsiz), or more transfers than
//    kMaxTransfersPerMessage (the FUSE ioctl retry carries at most 256 buffers), give EMSGSIZE.
//  - SPI_IOC_RD/WR_MODE and _MODE32: the emulated controller supports CPOL and CPHA only (modes
//    0 to 3); any other bit gives EINVAL. SPI_IOC_RD/WR_LSB_FIRST: MSB first only (writing 1
//    gives EINVAL), as the ICM-42688-P. SPI_IOC_RD/WR_BITS_PER_WORD: 8 only (0 means 8).
//    SPI_IOC_RD/WR_MAX_SPEED_HZ: any value above 0 (0 gives EINVAL). The mode and speed are
//    stored and reported, never passed to the peripheral.
//  - read(2) and write(2) are spidev's half-duplex transfers: one assertion each, zeros clocked
//    out on read, received bytes discarded on write, at most kMaxMessageBytes (EMSGSIZE).
//  - Any other ioctl gives ENOTTY. A peripheral.transfer() that returns false gives EIO (the
//    fault the daemon sees as an SPI transfer error) and ends the message there.
//
// Threads: the FUSE session runs single-threaded on a thread of its own, so requests (and
// peripheral calls) are serialised. The peripheral is called ONLY from that thread: an owner that
// also calls the peripheral (pushing samples into the model, reading its state) must make those
// calls safe against it, e.g. by serving a LockedSpiBus over the model and taking the same mutex.
// 64-bit clients only (the 32-bit compat ioctl layout is not handled).
//
// Needs /dev/cuse (modprobe cuse) and root (CAP_SYS_ADMIN); the test VM has both.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <utility>

#include "spi/SpiBus.hpp"

namespace qrecover::emu {

/// What the device did since start(). A snapshot of atomics, readable from any thread.
struct CuseSpidevCounters {
  /// SPI_IOC_MESSAGE ioctls, read() and write() calls carried out (reached the peripheral).
  std::uint64_t messages = 0;
  /// peripheral.transfer() calls, i.e. chip-select assertions.
  std::uint64_t transfers = 0;
  /// Bytes through the peripheral.
  std::uint64_t bytes = 0;
  /// peripheral.transfer() calls that returned false (each answered EIO).
  std::uint64_t errors = 0;
  /// Requests refused as invalid (EINVAL, EMSGSIZE, ENOTTY).
  std::uint64_t rejected = 0;
};

class CuseSpidev {
 public:
  /// spidev's default bufsiz: the most bytes one message, read() or write() carries [bytes].
  static constexpr std::size_t kMaxMessageBytes = 4096;
  /// The most transfers in one SPI_IOC_MESSAGE(n). The FUSE ioctl retry carries at most 256
  /// buffers (the array, n tx and n rx buffers).
  static constexpr std::size_t kMaxTransfersPerMessage = 64;

  /// Creates the character device /dev/<device_name> (1 to 64 characters of [A-Za-z0-9._-],
  /// e.g. "spidev0.0" or "spidev-qrecover-<pid>") serving `peripheral`, which must outlive the
  /// returned object, and returns once the node exists and can be opened. Fails when /dev/cuse is
  /// missing or cannot be opened (not root), the name is invalid or taken, or the kernel refuses
  /// the device, and then writes why to `*error` (if given).
  [[nodiscard]] static std::unique_ptr<CuseSpidev> start(const std::string& device_name,
                                                         spi::SpiBus& peripheral,
                                                         std::string* error = nullptr);

  /// Stops the session, joins its thread and waits until the node is gone. Idempotent.
  ~CuseSpidev();
  CuseSpidev(const CuseSpidev&) = delete;
  CuseSpidev& operator=(const CuseSpidev&) = delete;
  CuseSpidev(CuseSpidev&&) = delete;
  CuseSpidev& operator=(CuseSpidev&&) = delete;

  /// Ends the session (open file descriptors on the device then fail with ENODEV), joins the
  /// server thread and waits (at most 2 s) until the node is gone. Idempotent.
  void stop() noexcept;

  /// Pins the server thread to CPU `cpu` (0 to the number of CPUs - 1). Serve on the CPU of the
  /// client's thread (the daemon's loop CPU) where wake-ups across CPUs are slow: in the QEMU/TCG
  /// test VM on a loaded host, a SpidevBus transfer took 8 to 30 ms served from the other vCPU and
  /// 0.21 ms from the same one (cuse_spidev_vm_test prints both).
  /// False, and `*error` says why, if the kernel refuses.
  bool pinServerThread(int cpu, std::string* error = nullptr);

  /// "/dev/<device_name>".
  [[nodiscard]] const std::string& devicePath() const noexcept;
  [[nodiscard]] CuseSpidevCounters counters() const noexcept;
  /// The SPI mode last set by a client (0 to 3; 0 at start).
  [[nodiscard]] std::uint32_t mode() const noexcept;
  /// The clock last set by a client [Hz] (500 kHz at start, spidev's usual default).
  [[nodiscard]] std::uint32_t speedHz() const noexcept;

 private:
  struct Server;  // the FUSE session, its thread and the request handlers (CuseSpidev.cpp)

  explicit CuseSpidev(std::unique_ptr<Server> server) noexcept;
  std::unique_ptr<Server> server_;
};

/// A SpiBus over another under a mutex, to serve a peripheral that its owner also touches from
/// another thread: the owner takes the same mutex around its own calls. `before_transfer`, if
/// set, runs under the lock before each transfer (e.g. to bring the model's time up to now).
/// The bus, the mutex and the hook must outlive this object; the hook must not throw.
class LockedSpiBus final : public spi::SpiBus {
 public:
  LockedSpiBus(spi::SpiBus& inner, std::mutex& mutex, std::function<void()> before_transfer = {})
      : inner_(inner), mutex_(mutex), before_transfer_(std::move(before_transfer)) {}

  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override {
    const std::lock_guard lock(mutex_);
    if (before_transfer_) {
      before_transfer_();
    }
    return inner_.transfer(tx, rx);
  }

 private:
  spi::SpiBus& inner_;
  std::mutex& mutex_;
  std::function<void()> before_transfer_;
};

}  // namespace qrecover::emu
