#pragma once
// What the motors push now, from what they were told: each motor's thrust follows its command
// through the motor model (thrust = T_max (command V / V_nominal)^2) with a first-order lag of
// separate up and down time constants. The collision detector subtracts it from the measured
// specific force; esc.Status speeds arrive at 25 Hz and are too slow for that.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace qrecover::daemon {

class ExpectedThrust {
 public:
  struct Params {
    double max_thrust_n = 16.95;      ///< per motor at full command and nominal voltage [N]
    double nominal_voltage_v = 16.0;  ///< [V]
    double tau_up_s = 0.0125;         ///< [s], > 0
    double tau_down_s = 0.025;        ///< [s], > 0
  };
  explicit ExpectedThrust(const Params& params) noexcept : params_(params) {}

  /// The RawCommands sent (0..8191) over the dt_s [s] that follows, at battery voltage_v [V]
  /// (<= 0: nominal).
  void update(const std::array<std::int16_t, 4>& raw, double voltage_v, double dt_s) noexcept {
    const double v = voltage_v > 0.0 ? voltage_v : params_.nominal_voltage_v;
    for (std::size_t i = 0; i < raw.size(); ++i) {
      const double command = std::clamp(static_cast<double>(raw[i]) / 8191.0, 0.0, 1.0);
      const double speed_ratio = command * v / params_.nominal_voltage_v;
      const double target = params_.max_thrust_n * speed_ratio * speed_ratio;
      // The speed lags, not the thrust; the thrust's lag is close enough for a residual.
      const double tau = target > thrust_n_[i] ? params_.tau_up_s : params_.tau_down_s;
      thrust_n_[i] += (target - thrust_n_[i]) * (1.0 - std::exp(-dt_s / tau));
    }
  }
  [[nodiscard]] double totalN() const noexcept {
    return thrust_n_[0] + thrust_n_[1] + thrust_n_[2] + thrust_n_[3];
  }

 private:
  Params params_;
  std::array<double, 4> thrust_n_{};
};

}  // namespace qrecover::daemon
