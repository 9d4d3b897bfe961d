#pragma once
// The IDLING -> RECOVERY guard from a table qrecover-reach computed offline (the recovery
// capture set, docs/REACHABILITY.md): parsed and validated once at start, then evaluated every
// cycle by bilinear interpolation, O(1) and allocation-free.
//
// The table is the per-axis value V(theta, omega) on a 2-D grid: theta, the tilt about one
// horizontal body axis (control::tiltCoordinates), periodic over [-pi, pi); omega, the body rate
// about that axis [rad/s]. One table serves roll and pitch (qrecover-reach refuses a config whose
// two axes differ); the guard's value is the larger of the two axes' values, so it holds only
// where both axes are inside their capture sets. A rate outside the grid is outside the set, and
// covers() says so: FlightModes then ends IDLING at once (FlightModes.hpp).
//
// Pure: parse() takes the file's bytes (the daemon reads the file, daemon/core/RecoveryGuard),
// no I/O, no clock.
#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "control/FlightModes.hpp"
#include "control/GuardTableFormat.hpp"

namespace qrecover::control {

/// A named number a table must have been computed for (the running config's value).
struct GuardParameter {
  std::string name;
  double value = 0.0;
};

class GuardTable final : public ReachabilityGuard {
 public:
  /// The value of a state whose rate lies outside the grid: outside the set.
  static constexpr double kOutsideGrid = 1.0e3;

  /// Validates the file's bytes and takes the values: magic, version, header size, total size,
  /// both checksums, a 2-D grid with a periodic tilt over [-pi, pi) and a non-periodic rate axis,
  /// the sign convention, and that the table was computed for exactly `expected` (every name
  /// present, equal values, no other). On failure: nullopt, and `error` names `source`, the
  /// check that failed and, for a parameter, both values.
  static std::optional<GuardTable> parse(std::span<const std::byte> bytes,
                                         std::span<const GuardParameter> expected,
                                         std::string_view source, std::string* error);

  /// max over roll and pitch of axisValue(tilt, rate): <= 0 inside.
  [[nodiscard]] double value(const GuardState& state) const noexcept override;
  /// Both axes' rates lie on the grid (beyond it the value is kOutsideGrid and says nothing).
  [[nodiscard]] bool covers(const GuardState& state) const noexcept override;
  /// V at (tilt [rad], rate [rad/s]) by bilinear interpolation; kOutsideGrid beyond the rate axis.
  [[nodiscard]] double axisValue(double tilt_rad, double rate_rad_s) const noexcept;

  [[nodiscard]] const GuardTableHeader& header() const noexcept { return header_; }
  [[nodiscard]] std::size_t tiltNodes() const noexcept { return tilt_nodes_; }
  [[nodiscard]] std::size_t rateNodes() const noexcept { return rate_nodes_; }
  /// The tilt and rate of node (i, j) [rad, rad/s] and its value.
  [[nodiscard]] double tiltAt(std::size_t i) const noexcept;
  [[nodiscard]] double rateAt(std::size_t j) const noexcept;
  [[nodiscard]] double nodeValue(std::size_t i, std::size_t j) const noexcept {
    return values_[i * rate_nodes_ + j];
  }
  /// The parameter of that name in the table, nullopt if absent.
  [[nodiscard]] std::optional<double> parameter(std::string_view name) const noexcept;

 private:
  GuardTable() = default;

  GuardTableHeader header_{};
  std::vector<double> values_;  // tilt-major, tiltNodes x rateNodes
  std::size_t tilt_nodes_ = 0;
  std::size_t rate_nodes_ = 0;
  double tilt_min_ = 0.0;
  double tilt_step_ = 1.0;
  double rate_min_ = 0.0;
  double rate_max_ = 0.0;
  double rate_step_ = 1.0;
};

}  // namespace qrecover::control
