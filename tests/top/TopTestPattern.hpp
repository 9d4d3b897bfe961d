#pragma once
// What top_test_publisher publishes at cycle n, so that the test reading qrecover-top's screen
// can check every value shown against what was sent for the cycle number shown.
#include <cmath>
#include <cstdint>

#include "records/Records.hpp"

namespace qrecover::testing {

/// Whole degrees (exact on screen): 10..49, one step every 100 cycles.
inline int patternRollDeg(std::uint64_t n) {
  return 10 + static_cast<int>((n / 100) % 40);
}
inline std::int16_t patternCommand(std::uint64_t n, std::size_t motor) {
  return static_cast<std::int16_t>((n / 10 + 1500 * motor) % 8192);
}
inline std::int32_t patternRpm(std::uint64_t n, std::size_t motor) {
  return static_cast<std::int32_t>(10000 + 2000 * motor + (n / 20) % 1000);
}

inline daemon::CycleRecord patternCycle(std::uint64_t n, std::int64_t time_ns) {
  daemon::CycleRecord r{};
  r.cycle = n;
  r.time_ns = time_ns;
  r.state = daemon::VehicleState::kArmed;
  r.imu_status = daemon::ImuStatus::kReady;
  r.mode = (n / 1000) % 2 == 0 ? control::FlightMode::kNormal : control::FlightMode::kRecovery;
  const double half_roll = patternRollDeg(n) * 3.14159265358979323846 / 360.0;
  r.attitude_wxyz = {static_cast<float>(std::cos(half_roll)),
                     static_cast<float>(std::sin(half_roll)), 0.0F, 0.0F};
  for (std::size_t i = 0; i < 4; ++i) {
    r.command[i] = patternCommand(n, i);
    r.esc_rpm[i] = patternRpm(n, i);
  }
  r.battery_voltage_v = 15.5F;
  return r;
}

}  // namespace qrecover::testing
