#include "spi/SpidevBus.hpp"

#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <limits>
#include <system_error>
#include <utility>

namespace qrecover::spi {
namespace {

constexpr std::uint8_t kBitsPerWord = 8;

// ioctl() retried on EINTR: a signal to the process must not fail a set-up step.
template <typename T>
int ioctlRetrying(int fd, unsigned long request, T* argument) noexcept {
  int result = 0;
  do {
    result = ::ioctl(fd, request, argument);
  } while (result < 0 && errno == EINTR);
  return result;
}

}  // namespace

std::optional<SpidevBus> SpidevBus::open(const std::string& device, int mode,
                                         std::uint32_t speed_hz, std::string* error) {
  const auto fail = [&](const std::string& why, int error_number) -> std::optional<SpidevBus> {
    if (error != nullptr) {
      *error = "spidev \"" + device + "\": " + why;
      if (error_number != 0) {
        error->append(": ").append(std::system_category().message(error_number));
      }
    }
    return std::nullopt;
  };
  if (mode < 0 || mode > 3) {
    return fail("SPI mode " + std::to_string(mode) + " is not one of 0, 1, 2, 3", 0);
  }
  if (speed_hz == 0) {
    return fail("the SPI clock must be above 0 Hz", 0);
  }
  int fd = 0;
  do {
    fd = ::open(device.c_str(), O_RDWR | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  if (fd < 0) {
    return fail("open", errno);
  }
  // Owns fd from here on: every failure below closes it.
  SpidevBus bus(fd, mode, speed_hz);

  // The mode is one byte (SPI_IOC_WR_MODE). spidev keeps the controller's own bits (SPI_CS_HIGH
  // for a GPIO chip select), so only CPOL and CPHA are compared on read-back.
  std::uint8_t mode_set = static_cast<std::uint8_t>(mode);
  if (ioctlRetrying(fd, SPI_IOC_WR_MODE, &mode_set) < 0) {
    return fail("set SPI mode " + std::to_string(mode) + " (SPI_IOC_WR_MODE)", errno);
  }
  std::uint8_t mode_read = 0;
  if (ioctlRetrying(fd, SPI_IOC_RD_MODE, &mode_read) < 0) {
    return fail("read the SPI mode back (SPI_IOC_RD_MODE)", errno);
  }
  const int mode_back = static_cast<int>(mode_read & SPI_MODE_X_MASK);
  if (mode_back != mode) {
    return fail("SPI mode reads back " + std::to_string(mode_back) + " after setting " +
                    std::to_string(mode),
                0);
  }

  std::uint8_t bits_set = kBitsPerWord;
  if (ioctlRetrying(fd, SPI_IOC_WR_BITS_PER_WORD, &bits_set) < 0) {
    return fail("set 8 bits per word (SPI_IOC_WR_BITS_PER_WORD)", errno);
  }
  std::uint8_t bits_read = 0;
  if (ioctlRetrying(fd, SPI_IOC_RD_BITS_PER_WORD, &bits_read) < 0) {
    return fail("read the bits per word back (SPI_IOC_RD_BITS_PER_WORD)", errno);
  }
  // spidev reports 0 for the default word size, which is 8 bits.
  if (bits_read != kBitsPerWord && bits_read != 0) {
    return fail("bits per word read back " + std::to_string(bits_read) + " after setting 8", 0);
  }

  std::uint32_t speed_set = speed_hz;
  if (ioctlRetrying(fd, SPI_IOC_WR_MAX_SPEED_HZ, &speed_set) < 0) {
    return fail(
        "set the SPI clock to " + std::to_string(speed_hz) + " Hz (SPI_IOC_WR_MAX_SPEED_HZ)",
        errno);
  }
  std::uint32_t speed_read = 0;
  if (ioctlRetrying(fd, SPI_IOC_RD_MAX_SPEED_HZ, &speed_read) < 0) {
    return fail("read the SPI clock back (SPI_IOC_RD_MAX_SPEED_HZ)", errno);
  }
  if (speed_read != speed_hz) {
    return fail("SPI clock reads back " + std::to_string(speed_read) + " Hz after setting " +
                    std::to_string(speed_hz) + " Hz",
                0);
  }
  bus.mode_ = mode_back;
  bus.speed_hz_ = speed_read;
  return bus;
}

SpidevBus::~SpidevBus() {
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

SpidevBus::SpidevBus(SpidevBus&& other) noexcept
    : SpiBus(other),
      fd_(std::exchange(other.fd_, -1)),
      mode_(other.mode_),
      speed_hz_(other.speed_hz_),
      counters_(other.counters_) {}

SpidevBus& SpidevBus::operator=(SpidevBus&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) {
      ::close(fd_);
    }
    fd_ = std::exchange(other.fd_, -1);
    mode_ = other.mode_;
    speed_hz_ = other.speed_hz_;
    counters_ = other.counters_;
  }
  return *this;
}

bool SpidevBus::transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept {
  ++counters_.transfers;
  if (tx.size() != rx.size() || tx.size() > std::numeric_limits<std::uint32_t>::max()) {
    ++counters_.errors;
    counters_.last_errno = EINVAL;
    return false;
  }
  // Zeroed first: the kernel wants the unused fields (delay, nbits, word delay) to be 0.
  spi_ioc_transfer xfer{};
  xfer.tx_buf = reinterpret_cast<std::uintptr_t>(tx.data());
  xfer.rx_buf = reinterpret_cast<std::uintptr_t>(rx.data());
  xfer.len = static_cast<std::uint32_t>(tx.size());
  xfer.speed_hz = speed_hz_;
  xfer.bits_per_word = kBitsPerWord;
  // Returns the bytes transferred on success.
  if (ioctlRetrying(fd_, SPI_IOC_MESSAGE(1), &xfer) < 0) {
    ++counters_.errors;
    counters_.last_errno = errno;
    return false;
  }
  return true;
}

}  // namespace qrecover::spi
