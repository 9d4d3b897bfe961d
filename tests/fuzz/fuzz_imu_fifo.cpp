// The ICM-42688-P driver on corrupted sensor data: the register model answers the driver's
// configuration as the real sensor does, and the fuzzer rewrites what the FIFO reads return
// (the count and the records: bad headers, impossible counts, -32768 samples, torn packets).
// Invariants: poll() never returns more samples than asked for nor more than the burst can hold,
// and every sample it returns is finite.
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>

#include "spi/SpiBus.hpp"
#include "spi/icm42688/Icm42688Driver.hpp"
#include "spi/icm42688/Registers.hpp"
#include "tests/fuzz/FuzzInput.hpp"
#include "tools/emulator/imu/Icm42688Model.hpp"

namespace {

using namespace qrecover;

class CorruptingBus final : public spi::SpiBus {
 public:
  CorruptingBus(emu::Icm42688Model& model, fuzz::FuzzInput& in) noexcept : model_(model), in_(in) {}

  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override {
    if (!model_.transfer(tx, rx)) {
      return false;
    }
    const std::uint8_t address = tx.empty() ? 0 : static_cast<std::uint8_t>(tx[0] & 0x7FU);
    const bool read = !tx.empty() && (tx[0] & spi::icm42688::kReadFlag) != 0;
    if (read && address >= spi::icm42688::reg::kFifoCountH &&
        address <= spi::icm42688::reg::kFifoData) {
      const std::uint8_t action = in_.byte();
      if ((action & 0x3U) == 1) {
        return false;  // a failed transfer (EIO)
      }
      if ((action & 0x3U) >= 2) {  // XOR: a zero byte keeps the model's value
        for (std::size_t i = 1; i < rx.size(); ++i) {
          rx[i] = static_cast<std::uint8_t>(rx[i] ^ in_.byte());
        }
      }
    }
    return true;
  }

 private:
  emu::Icm42688Model& model_;
  fuzz::FuzzInput& in_;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::FuzzInput in(data, size);
  emu::Icm42688Model model;
  CorruptingBus bus(model, in);
  spi::Icm42688Driver driver(bus, {});
  std::array<spi::Icm42688Sample, spi::Icm42688Driver::kMaxSamplesPerPoll> out{};
  std::int64_t now_ns = 0;
  for (int cycle = 0; cycle < 400 && !in.empty(); ++cycle) {
    now_ns += 1'000'000;
    model.setTime(now_ns);
    const int samples = in.byte() % 4;  // the sensor's own pace varies too
    for (int i = 0; i < samples; ++i) {
      model.pushSample({0.1, -0.2, -9.8}, {0.01, 0.02, -0.03}, 25.0);
    }
    const std::size_t asked = 1 + in.byte() % out.size();
    const std::size_t got = driver.poll(now_ns, std::span(out).first(asked));
    fuzz::require(got <= asked);
    for (std::size_t i = 0; i < got; ++i) {
      for (std::size_t axis = 0; axis < 3; ++axis) {
        fuzz::require(std::isfinite(out[i].accel_m_s2[axis]) &&
                      std::isfinite(out[i].gyro_rad_s[axis]));
      }
    }
  }
  return 0;
}
