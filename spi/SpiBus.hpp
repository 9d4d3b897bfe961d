#pragma once
// The one way a driver talks to an SPI peripheral (ArduPilot's AP_HAL::SPIDevice, cut down to
// what the ICM-42688-P needs). Backends: SpidevBus (Linux spidev, the vehicle and every HIL test)
// and, in tests and the emulator, the register model of the peripheral itself.
#include <cstdint>
#include <span>

namespace qrecover::spi {

class SpiBus {
 public:
  virtual ~SpiBus() = default;
  /// One full-duplex transfer under one chip-select assertion: tx.size() == rx.size() bytes go
  /// out, and rx[i] is what arrived while tx[i] was clocked out. Returns false on a bus error
  /// (the backend counts it); rx is then unspecified. Must not allocate: it is called from the
  /// real-time loop.
  virtual bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept = 0;

 protected:
  SpiBus() = default;
  SpiBus(const SpiBus&) = default;
  SpiBus& operator=(const SpiBus&) = default;
};

}  // namespace qrecover::spi
