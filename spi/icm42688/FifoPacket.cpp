#include "spi/icm42688/FifoPacket.hpp"

#include <cstddef>

namespace qrecover::spi::icm42688 {
namespace {

void put16(std::span<std::uint8_t, kPacket3Bytes> out, std::size_t at, std::uint16_t v,
           bool big_endian) noexcept {
  const auto hi = static_cast<std::uint8_t>(v >> 8U);
  const auto lo = static_cast<std::uint8_t>(v & 0xFFU);
  out[at] = big_endian ? hi : lo;
  out[at + 1] = big_endian ? lo : hi;
}

std::uint16_t get16(std::span<const std::uint8_t, kPacket3Bytes> in, std::size_t at) noexcept {
  return static_cast<std::uint16_t>((static_cast<unsigned>(in[at]) << 8U) | in[at + 1]);
}

}  // namespace

void encodeFifoPacket3(const FifoPacket3& packet, std::span<std::uint8_t, kPacket3Bytes> out,
                       bool big_endian) noexcept {
  out[0] = packet.header;
  for (std::size_t i = 0; i < 3; ++i) {
    put16(out, 1 + 2 * i, static_cast<std::uint16_t>(packet.accel[i]), big_endian);
    put16(out, 7 + 2 * i, static_cast<std::uint16_t>(packet.gyro[i]), big_endian);
  }
  out[13] = static_cast<std::uint8_t>(packet.temperature);
  put16(out, 14, packet.timestamp_us, big_endian);
}

FifoPacket3 decodeFifoPacket3(std::span<const std::uint8_t, kPacket3Bytes> in) noexcept {
  FifoPacket3 p;
  p.header = in[0];
  for (std::size_t i = 0; i < 3; ++i) {
    p.accel[i] = static_cast<std::int16_t>(get16(in, 1 + 2 * i));
    p.gyro[i] = static_cast<std::int16_t>(get16(in, 7 + 2 * i));
  }
  p.temperature = static_cast<std::int8_t>(in[13]);
  p.timestamp_us = get16(in, 14);
  return p;
}

bool hasInvalidSample(const FifoPacket3& packet) noexcept {
  for (std::size_t i = 0; i < 3; ++i) {
    if (packet.accel[i] == kInvalidSample || packet.gyro[i] == kInvalidSample) {
      return true;
    }
  }
  return false;
}

}  // namespace qrecover::spi::icm42688
