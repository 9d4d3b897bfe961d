#pragma once
// A reference decoder of the DroneCAN messages the daemon reads, written from the DSDL and the
// specification's bit layout (4.1 "Transfer payload"; libcanard's canardDecodeScalar) one bit at a
// time, independently of the production codec (can/dronecan/BitReader, Float16, the message
// decoders). The fuzz target and the codec tests hold the production codec to it.
//
// Bit layout: the payload is a bit stream, most significant bit of each byte first. A field of n
// bits is read from it into bytes, 8 bits each, the last (n % 8) bits right-aligned in a final
// byte; the bytes are then the value, least significant first.
#include <array>
#include <bit>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>

namespace qrecover::testing::reference {

class BitStream {
 public:
  explicit BitStream(std::span<const std::uint8_t> payload) : payload_(payload) {}

  /// n bits [1, 64] as an unsigned value; nothing once the payload is exhausted.
  std::optional<std::uint64_t> bits(unsigned n) {
    if (n == 0 || n > 64 || offset_ + n > payload_.size() * 8U) {
      return std::nullopt;
    }
    std::uint64_t value = 0;
    for (unsigned byte = 0; byte * 8U < n; ++byte) {
      const unsigned width = std::min(8U, n - byte * 8U);
      std::uint64_t chunk = 0;
      for (unsigned i = 0; i < width; ++i) {
        chunk = (chunk << 1U) | bit(offset_++);
      }
      value |= chunk << (8U * byte);
    }
    return value;
  }

  /// n bits [2, 64] as a two's complement value.
  std::optional<std::int64_t> signedBits(unsigned n) {
    const std::optional<std::uint64_t> raw = bits(n);
    if (!raw) {
      return std::nullopt;
    }
    const bool negative = n < 64 && ((*raw >> (n - 1U)) & 1U) != 0;
    return negative ? static_cast<std::int64_t>(*raw) - (std::int64_t{1} << n)
                    : static_cast<std::int64_t>(*raw);
  }

  /// IEEE 754 binary16, widened to binary32 (every half is exactly a float).
  std::optional<float> float16() {
    const std::optional<std::uint64_t> raw = bits(16);
    if (!raw) {
      return std::nullopt;
    }
    const bool negative = (*raw & 0x8000U) != 0;
    const auto exponent = static_cast<int>((*raw >> 10U) & 0x1FU);
    const auto mantissa = static_cast<double>(*raw & 0x3FFU);
    double magnitude = 0.0;
    if (exponent == 0x1F) {
      magnitude = mantissa == 0.0 ? std::numeric_limits<double>::infinity()
                                  : std::numeric_limits<double>::quiet_NaN();
    } else if (exponent == 0) {
      magnitude = std::ldexp(mantissa, -24);  // subnormal: m * 2^-24
    } else {
      magnitude = std::ldexp(1024.0 + mantissa, exponent - 25);  // (1 + m/1024) * 2^(e - 15)
    }
    return static_cast<float>(negative ? -magnitude : magnitude);
  }

 private:
  [[nodiscard]] std::uint64_t bit(std::size_t index) const {
    return (payload_[index / 8U] >> (7U - index % 8U)) & 1U;
  }

  std::span<const std::uint8_t> payload_;
  std::size_t offset_ = 0;
};

/// uavcan.equipment.esc.Status (1034).
struct EscStatus {
  std::uint32_t error_count = 0;
  float voltage_v = 0.0F, current_a = 0.0F, temperature_k = 0.0F;
  std::int32_t rpm = 0;
  std::uint8_t power_rating_pct = 0;
  std::uint8_t esc_index = 0;
};

inline std::optional<EscStatus> decodeEscStatus(std::span<const std::uint8_t> payload) {
  BitStream in(payload);
  const auto error_count = in.bits(32);
  const auto voltage = in.float16();
  const auto current = in.float16();
  const auto temperature = in.float16();
  const auto rpm = in.signedBits(18);
  const auto power = in.bits(7);
  const auto index = in.bits(5);
  if (!error_count || !voltage || !current || !temperature || !rpm || !power || !index) {
    return std::nullopt;
  }
  return EscStatus{.error_count = static_cast<std::uint32_t>(*error_count),
                   .voltage_v = *voltage,
                   .current_a = *current,
                   .temperature_k = *temperature,
                   .rpm = static_cast<std::int32_t>(*rpm),
                   .power_rating_pct = static_cast<std::uint8_t>(*power),
                   .esc_index = static_cast<std::uint8_t>(*index)};
}

/// uavcan.protocol.NodeStatus (341).
struct NodeStatus {
  std::uint32_t uptime_s = 0;
  std::uint8_t health = 0, mode = 0, sub_mode = 0;
  std::uint16_t vendor_specific_status_code = 0;
};

inline std::optional<NodeStatus> decodeNodeStatus(std::span<const std::uint8_t> payload) {
  BitStream in(payload);
  const auto uptime = in.bits(32);
  const auto health = in.bits(2);
  const auto mode = in.bits(3);
  const auto sub_mode = in.bits(3);
  const auto vendor = in.bits(16);
  if (!uptime || !health || !mode || !sub_mode || !vendor) {
    return std::nullopt;
  }
  return NodeStatus{.uptime_s = static_cast<std::uint32_t>(*uptime),
                    .health = static_cast<std::uint8_t>(*health),
                    .mode = static_cast<std::uint8_t>(*mode),
                    .sub_mode = static_cast<std::uint8_t>(*sub_mode),
                    .vendor_specific_status_code = static_cast<std::uint16_t>(*vendor)};
}

/// uavcan.equipment.esc.RawCommand (1030): int14[<=20], the last field of the message, so its
/// length is what the payload holds (tail array optimisation).
struct RawCommand {
  std::size_t count = 0;
  std::array<std::int16_t, 20> cmd{};
};

inline std::optional<RawCommand> decodeRawCommand(std::span<const std::uint8_t> payload) {
  if (payload.size() * 8U > 20U * 14U + 7U) {
    return std::nullopt;  // more than 20 items and their padding
  }
  BitStream in(payload);
  RawCommand message;
  message.count = payload.size() * 8U / 14U;
  for (std::size_t i = 0; i < message.count; ++i) {
    message.cmd[i] = static_cast<std::int16_t>(*in.signedBits(14));
  }
  return message;
}

/// uavcan.equipment.safety.ArmingStatus (1100).
inline std::optional<std::uint8_t> decodeArmingStatus(std::span<const std::uint8_t> payload) {
  BitStream in(payload);
  const auto status = in.bits(8);
  return status ? std::optional<std::uint8_t>(static_cast<std::uint8_t>(*status)) : std::nullopt;
}

/// The same value, bit for bit, or both NaN.
inline bool sameFloat(float a, float b) {
  return (std::isnan(a) && std::isnan(b)) ||
         std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
}

}  // namespace qrecover::testing::reference
