#pragma once
// Reads a fuzzer's byte string as a stream of small values (what FuzzedDataProvider does, cut
// down to what the targets here need): once the bytes run out every read returns zero.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>

namespace qrecover::fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) noexcept : bytes_(data, size) {}

  [[nodiscard]] bool empty() const noexcept { return at_ >= bytes_.size(); }

  std::uint8_t byte() noexcept { return empty() ? 0 : bytes_[at_++]; }

  /// The bytes not read yet.
  [[nodiscard]] std::span<const std::uint8_t> rest() const noexcept {
    return bytes_.subspan(std::min(at_, bytes_.size()));
  }

  template <typename T>
  T value() noexcept {
    T out = 0;
    for (std::size_t i = 0; i < sizeof(T); ++i) {
      out = static_cast<T>(out | static_cast<T>(static_cast<T>(byte()) << (8 * i)));
    }
    return out;
  }

 private:
  std::span<const std::uint8_t> bytes_;
  std::size_t at_ = 0;
};

/// A fuzz target's invariant: violating it is a crash the fuzzer reports (and keeps the input).
inline void require(bool holds) {
  if (!holds) {
    __builtin_trap();
  }
}

}  // namespace qrecover::fuzz
