#pragma once
// The state file a running daemon leaves for its successor: while the vehicle is armed in flight,
// the service thread (daemon/shell/ServiceSupervisor.hpp) writes the latest cycle's state, mode,
// attitude and gyro bias to $RUNTIME_DIRECTORY/flight-state at 20 Hz, and removes it when the
// vehicle is no longer in flight or the daemon stops cleanly. A daemon that systemd restarted
// after a crash (kill -9, a fault) finds it: written within the last second and armed in flight,
// it resumes armed in RECOVERY (docs/OPERATIONS.md); otherwise it never arms by itself.
//
// /run is a tmpfs, so the file never survives a reboot, and CLOCK_MONOTONIC, which stamps it, is
// the same clock in every process of one boot.
//
// The format is text, one "key value..." per line, so that a person can read it on the vehicle:
//   qrecover-flight-state 1
//   written_ns 123456789000
//   state armed
//   mode RECOVERY
//   attitude_wxyz 0.99 0.01 -0.02 0.1
//   gyro_bias_rad_s 0.001 -0.002 0.0005
//   end
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "daemon/core/Records.hpp"

namespace qrecover::daemon {

struct FlightState {
  std::int64_t written_ns = 0;  ///< CLOCK_MONOTONIC when the writer took it
  VehicleState state = VehicleState::kDisarmed;
  control::FlightMode mode = control::FlightMode::kNormal;
  std::array<double, 4> attitude_wxyz{1.0, 0.0, 0.0, 0.0};  ///< world (NED) from body (FRD)
  std::array<double, 3> gyro_bias_rad_s{};
};

/// A successor resumes only from a file written at most this long before it looked [ns].
inline constexpr std::int64_t kFlightStateMaxAgeNs = 1'000'000'000;

/// Whether a cycle shows the vehicle armed in flight: ARMED or FAILSAFE, and either outside
/// NORMAL (a collision, a recovery), or flying a setpoint stream, or with the controller making a
/// collective (FAILSAFE's descent). Armed on the ground at idle is not in flight.
[[nodiscard]] bool armedInFlight(const CycleRecord& cycle) noexcept;

/// The state to write for `cycle`, stamped `now_ns`.
[[nodiscard]] FlightState flightStateOf(const CycleRecord& cycle, std::int64_t now_ns) noexcept;

[[nodiscard]] std::string formatFlightState(const FlightState& state);
/// Nothing if `text` is not a complete file of this format (a torn or foreign file).
[[nodiscard]] std::optional<FlightState> parseFlightState(std::string_view text);

/// Writes `state` to `path` atomically (a temporary file renamed over it); false and `error` if
/// it could not.
bool writeFlightState(const std::string& path, const FlightState& state, std::string& error);
/// The file at `path`, or nothing if there is none or it does not parse.
[[nodiscard]] std::optional<FlightState> readFlightState(const std::string& path);

/// Whether a successor that read `state` at `now_ns` resumes in flight: a complete file, written
/// at most `max_age_ns` before (and not in the future), with the vehicle armed.
[[nodiscard]] bool resumesInFlight(const std::optional<FlightState>& state, std::int64_t now_ns,
                                   std::int64_t max_age_ns = kFlightStateMaxAgeNs) noexcept;

}  // namespace qrecover::daemon
