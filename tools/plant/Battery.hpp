#pragma once
// The 4S 2300 mAh LiPo of the paper's airframe: open-circuit voltage from the state of charge,
// an internal resistance, the electrical load of the four rotors, and the terminal voltage that
// sags under it. Pure.
//
// Open-circuit voltage per cell, piecewise linear in SoC through (0, 3.30) (0.05, 3.55)
// (0.10, 3.65) (0.20, 3.70) (0.50, 3.80) (0.80, 3.95) (1.00, 4.20) V: the usual shape of a LiPo
// discharge curve at low rate (steep ends, a flat middle), good to about 0.05 V per cell.
//
// Load: each rotor draws the electrical power P_full (w / w_max)^3. Propeller power grows with
// speed cubed (P ~ T^1.5 from momentum theory, T ~ w^2), so this is momentum theory with one
// calibrated constant standing in for the figure of merit and the motor/ESC efficiency:
// P_full = 35 A x 16 V = 560 W per rotor at full speed, the current a 2306 motor on a 5-inch prop
// draws at full throttle on 4S (momentum theory alone gives 396 W of ideal induced power at
// 16.95 N through a 5-inch disc, so the overall efficiency is about 0.7). Plus the ESCs' own draw.
//
// Terminal voltage: V = E - R I with I = P / V + I_idle, i.e. V^2 - (E - R I_idle) V + P R = 0,
// whose larger root is taken (the other is the unstable, collapsing branch). Beyond the maximum
// power the pack can deliver, V stays at its value there, (E - R I_idle) / 2.
#include <array>

namespace qrecover::plant {

struct BatteryParams {
  int cells = 4;                           ///< series cells [1, 12]
  double capacity_mah = 2300.0;            ///< [mAh], > 0
  double internal_resistance_ohm = 0.020;  ///< pack, a healthy 2300 mAh 4S at 45C+ [ohm], >= 0
  double initial_soc = 1.0;                ///< state of charge at start [0, 1]
  double full_speed_power_w = 560.0;       ///< electrical power of one rotor at max speed [W], >= 0
  double idle_current_a = 0.4;             ///< the four ESCs and the flight computer [A], >= 0
};

/// Open-circuit voltage of the pack at a state of charge in [0, 1] [V].
double openCircuitVoltage(const BatteryParams& params, double soc);

class Battery {
 public:
  explicit Battery(const BatteryParams& params);

  /// Recomputes voltage and current for the rotors' speed ratios w / w_max.
  void updateLoad(const std::array<double, 4>& speed_ratio);
  /// Integrates the current over dt_s [s] into the state of charge.
  void step(double dt_s);

  [[nodiscard]] double voltageV() const { return voltage_v_; }
  [[nodiscard]] double currentA() const { return current_a_; }
  [[nodiscard]] double soc() const { return soc_; }
  [[nodiscard]] double openCircuitVoltageV() const { return openCircuitVoltage(params_, soc_); }

 private:
  BatteryParams params_;
  double soc_;
  double voltage_v_;
  double current_a_;
};

}  // namespace qrecover::plant
