#pragma once
// The controller's model of a motor + ESC, the inverse of what the plant does (tools/plant/Motor):
// speed proportional to command * V / V_nominal, thrust proportional to speed^2, so
//   thrust = T_max (command V / V_nominal)^2,   command = sqrt(thrust / T_max) V_nominal / V
// (battery-voltage compensation: a sagging battery gets a larger command for the same thrust).
// Commands are DroneCAN RawCommand values 0..8191; the idle floor is the armed idle command (0.06
// of full scale = 491), below which the controller never commands a spinning motor (a stopped
// sensorless motor needs about 0.1 s to restart). Pure.
#include <array>
#include <cstdint>

namespace qrecover::control {

struct MotorModelParams {
  double max_thrust_n = 16.95;      ///< thrust per motor at command 1 and nominal voltage [N], > 0
  double nominal_voltage_v = 16.0;  ///< battery voltage of max_thrust_n [V], > 0
  std::int16_t idle_raw = 491;      ///< idle floor, round(0.06 * 8191) [RawCommand], 0..8191
  std::int16_t full_scale_raw = 8191;  ///< RawCommand of command 1 [RawCommand]
  /// Voltages outside [min, max] are not trusted [V]: a reading below min_voltage_v (a missing or
  /// broken measurement) uses the nominal voltage, one above max_voltage_v is clamped.
  double min_voltage_v = 8.0;
  double max_voltage_v = 18.0;
};

/// Thrust range per motor at one battery voltage [N]: idle floor to command 1.
struct ThrustLimits {
  double min_n = 0.0;
  double max_n = 0.0;
};

class MotorModel {
 public:
  explicit MotorModel(const MotorModelParams& params = MotorModelParams{}) : params_(params) {}
  [[nodiscard]] const MotorModelParams& params() const { return params_; }

  /// The voltage the model uses for a measured one [V] (see min/max_voltage_v).
  [[nodiscard]] double usableVoltage(double battery_voltage_v) const;
  /// Idle floor command in [0, 1].
  [[nodiscard]] double idleCommand() const;
  /// Thrust at command [0, 1] and voltage [V] -> [N].
  [[nodiscard]] double thrustAt(double command_0_1, double battery_voltage_v) const;
  /// The thrust range at this voltage [N].
  [[nodiscard]] ThrustLimits limits(double battery_voltage_v) const;
  /// Command in [idle, 1] for a thrust [N] at this voltage (voltage compensated).
  [[nodiscard]] double commandFor(double thrust_n, double battery_voltage_v) const;
  /// RawCommand of a command in [0, 1], rounded, held within [idle_raw, full_scale_raw].
  [[nodiscard]] std::int16_t rawCommand(double command_0_1) const;

 private:
  MotorModelParams params_;
};

}  // namespace qrecover::control
