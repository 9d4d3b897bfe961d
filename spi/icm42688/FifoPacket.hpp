#pragma once
// One FIFO packet-3 record of the ICM-42688-P (datasheet 6.1, 16 bytes, big-endian as the
// chip's reset default): header, accel x y z (int16), gyro x y z (int16), temperature (int8),
// timestamp (uint16, microseconds, wrapping). The model encodes, the driver decodes.
#include <array>
#include <cstdint>
#include <span>

#include "spi/icm42688/Registers.hpp"

namespace qrecover::spi::icm42688 {

struct FifoPacket3 {
  std::uint8_t header = header::kPacket3;
  std::array<std::int16_t, 3> accel{};  ///< raw accelerometer, sensor axes [LSB]
  std::array<std::int16_t, 3> gyro{};   ///< raw gyroscope, sensor axes [LSB]
  std::int8_t temperature = 0;          ///< degC = value / 2.07 + 25 [LSB]
  std::uint16_t timestamp_us = 0;       ///< ODR timestamp, wraps every 65.536 ms [us]
};

/// Writes `packet` as 16 bytes: big-endian (INTF_CONFIG0 SENSOR_DATA_ENDIAN = 1) or
/// little-endian.
void encodeFifoPacket3(const FifoPacket3& packet, std::span<std::uint8_t, kPacket3Bytes> out,
                       bool big_endian = true) noexcept;

/// Reads 16 big-endian bytes; does not validate (see isValidPacket3Header, hasInvalidSample).
FifoPacket3 decodeFifoPacket3(std::span<const std::uint8_t, kPacket3Bytes> in) noexcept;

/// A packet-3 header: no FIFO-empty bit, accel and gyro present, 16-bit data, ODR timestamp.
constexpr bool isValidPacket3Header(std::uint8_t h) noexcept {
  return (h & header::kPacket3Mask) == header::kPacket3;
}

/// Whether an axis carries the invalid-sample marker -32768 (sensor not ready or off).
bool hasInvalidSample(const FifoPacket3& packet) noexcept;

}  // namespace qrecover::spi::icm42688
