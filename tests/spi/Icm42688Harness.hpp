#pragma once
// The ICM-42688-P driver against the register model, in-process: a sample clock (the IMU's,
// with an optional rate error) pushes samples into the model, a poll clock (the loop's) polls
// the driver. Every pushed sample carries its index k in the raw gyro x value, so that a test
// can tell which samples came out, and how often.
#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "spi/SpiBus.hpp"
#include "spi/icm42688/Icm42688Driver.hpp"
#include "tools/emulator/imu/Icm42688Model.hpp"

namespace qrecover::spi::test {

/// One transfer as the bus saw it.
struct Transfer {
  std::int64_t time_ns;
  std::vector<std::uint8_t> tx;
  bool write() const { return !tx.empty() && (tx[0] & 0x80U) == 0; }
};

/// Passes every transfer to the model and keeps a copy.
class RecordingBus final : public SpiBus {
 public:
  explicit RecordingBus(emu::Icm42688Model& model) : model_(model) {}
  bool transfer(std::span<const std::uint8_t> tx, std::span<std::uint8_t> rx) noexcept override {
    if (recording) {
      log.push_back({*now_ns, std::vector<std::uint8_t>(tx.begin(), tx.end())});
    }
    return model_.transfer(tx, rx);
  }
  bool recording = true;
  std::vector<Transfer> log;
  const std::int64_t* now_ns = nullptr;

 private:
  emu::Icm42688Model& model_;
};

/// Raw gyro LSB at +-2000 dps, in rad/s.
inline constexpr double kGyroLsb_rad_s = std::numbers::pi / 180.0 / 16.4;
/// Raw accel LSB at +-16 g, in m/s^2.
inline constexpr double kAccelLsb_m_s2 = 9.80665 / 2048.0;

/// The index a pushed sample carries, back from the driver's output.
inline int indexOf(const Icm42688Sample& s) {
  return static_cast<int>(std::lround(static_cast<double>(s.gyro_rad_s[0]) / kGyroLsb_rad_s)) +
         15000;
}

class Harness {
 public:
  explicit Harness(Icm42688DriverConfig config = {}, double imu_rate_error_ppm = 0.0)
      : bus(model),
        driver(bus, config),
        poll_period_ns(config.poll_period_ns),
        rate_error_ppm(imu_rate_error_ppm) {
    bus.now_ns = &now_ns;
  }

  /// Advances the IMU's sample clock to `until_ns`, pushing every sample due.
  void runImuUntil(std::int64_t until_ns) {
    while (true) {
      const int rate = model.sampleRateHz();
      if (rate == 0) {
        next_sample_ns = -1;
        break;
      }
      const double period_ns = 1e9 / rate * (1.0 + rate_error_ppm * 1e-6);
      if (next_sample_ns < 0) {
        next_sample_exact_ns = static_cast<double>(now_ns) + period_ns;
        next_sample_ns = static_cast<std::int64_t>(next_sample_exact_ns);
      }
      if (next_sample_ns > until_ns) {
        break;
      }
      model.setTime(next_sample_ns);
      pushIndexed();
      next_sample_exact_ns += period_ns;
      next_sample_ns = static_cast<std::int64_t>(next_sample_exact_ns);
    }
    model.setTime(until_ns);
  }

  /// The sample with index `next_index` (distinct LSBs every sample: never "frozen").
  void pushIndexed() {
    const int k = next_index++;
    const double gx = (k % 30000 - 15000) * kGyroLsb_rad_s;
    model.pushSample({0.1 + (k % 7) * kAccelLsb_m_s2, -0.2, -9.80665}, {gx, 0.01, -0.02}, 30.0);
  }

  /// One loop cycle: time moves by a poll period, the IMU samples, the driver polls.
  std::size_t cycle() {
    now_ns += poll_period_ns;
    runImuUntil(now_ns);
    const std::size_t n = driver.poll(now_ns, out);
    last_cycle_samples = n;
    for (std::size_t i = 0; i < n; ++i) {
      collected.push_back(out[i]);
    }
    return n;
  }

  /// Cycles until the driver runs (at most `limit` cycles); true if it does.
  bool runUntilRunning(int limit = 2000) {
    for (int i = 0; i < limit; ++i) {
      cycle();
      if (driver.running()) {
        return true;
      }
    }
    return false;
  }

  /// Cycles while the driver runs; returns the cycles it kept running (at most `limit`).
  int cyclesWhileRunning(int limit) {
    for (int i = 0; i < limit; ++i) {
      cycle();
      if (!driver.running()) {
        return i;
      }
    }
    return limit;
  }

  emu::Icm42688Model model;
  RecordingBus bus;
  Icm42688Driver driver;
  std::int64_t now_ns = 0;
  std::int64_t poll_period_ns;
  double rate_error_ppm;
  std::int64_t next_sample_ns = -1;
  double next_sample_exact_ns = 0.0;
  int next_index = 0;
  std::array<Icm42688Sample, Icm42688Driver::kMaxSamplesPerPoll> out{};
  std::vector<Icm42688Sample> collected;
  std::size_t last_cycle_samples = 0;
};

}  // namespace qrecover::spi::test
