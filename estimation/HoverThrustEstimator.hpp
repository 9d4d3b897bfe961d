#pragma once
// The collective thrust that holds the vehicle up, learnt in flight (after PX4's
// mc_hover_thrust_estimator: one state, a Kalman filter, the measurement from the accelerometer).
//
// The accelerometer along the thrust axis (body -z) reads the thrust per mass, s = T / m, in any
// attitude and whatever the vertical acceleration: climbing, sinking or tilted, the rotors' force
// is the only large one along that axis (rotor drag acts in the rotor plane). The thrust the
// motors make is known only as the controller models it, T_model (commands, the motor model, the
// battery voltage, the motor lag: ExpectedThrust). The filter learns the ratio
//   x = s / (g T_model / H_nom),       H_nom = m_config g,
// which is 1 for the configured vehicle, m_config / m for a heavier or lighter one and lower for
// weaker motors; the hover thrust in the controller's terms is H = H_nom / x, the ratio H / H_nom
// is what multiplies the collectives. The model s = (g T_model / H_nom) x is linear in x: the
// filter is exact, no linearisation (PX4 estimates H with a linearised one).
//
//   predict:  P += q^2 dt                                    (the vehicle changes slowly)
//   update:   h = g T_model / H_nom,  nu = s - h x,  S = h^2 P + r^2
//             nu clamped to +-gate sqrt(S)                   (a bump, a vibration burst)
//             K = P h / S,  x += K nu,  P -= K h P
//   bounds:   H / H_nom within [min_ratio, max_ratio]
//
// Observable only in the air: on the ground (or held) s stays g whatever T_model, and an update
// there would pull H toward the thrust of a spool-up. update() therefore learns nothing until
// T_model has first reached takeoff_thrust_share of H (held at hover thrust every estimate fits
// and nothing moves), and never below min_learn_thrust_ratio of H_nom; the caller learns only
// while flying, out of contact and unsaturated, and resets on the ground (docs/VEHICLE.md).
// Pure: no I/O, no clock (dt is passed in), no allocation.

namespace qrecover::estimation {

struct HoverThrustEstimatorParams {
  double nominal_hover_n = 0.536 * 9.80665;  ///< H_nom = m_config g [N], > 0
  /// Bounds of H / H_nom [-], 0 < min_ratio <= 1 <= max_ratio: the collectives never go beyond.
  double min_ratio = 0.6;
  double max_ratio = 1.6;
  /// q: how fast x may drift (battery sag the voltage model misses, a payload) [1/sqrt(s)], >= 0.
  /// With r below it sets the time constant of the learning, about r / (g q) sqrt(dt) [s]: 0.05 s
  /// at 1 kHz, fast enough that a vehicle released (or recovered) with the wrong hover thrust
  /// sinks by centimetres only; the ratio's noise is then about r / g sqrt(dt / (2 tau)).
  double process_noise_1_sqrt_s = 0.03;
  /// r: the accelerometer's noise along the thrust axis per sample, with the rotors' vibration
  /// and the thrust model's error [m/s^2], > 0.
  double measurement_noise_m_s2 = 0.5;
  /// Innovations are clamped to this many standard deviations [-], > 0.
  double innovation_gate = 3.0;
  /// Standard deviation of x after a reset [-], > 0: learns the first 20 % within a few samples.
  double initial_std = 0.2;
  /// No learning below this share of H_nom in T_model [-], in [0, 1] (idle, a spool-up).
  double min_learn_thrust_ratio = 0.5;
  /// Learning starts once T_model has reached this share of H [-], in (0, 1], after a reset:
  /// a spool-up on the ground (or in a hand) is thrust below H with s = g, which an update would
  /// read as a lighter vehicle. From then on the filter takes every sample the caller gives.
  double takeoff_thrust_share = 0.99;
};

class HoverThrustEstimator {
 public:
  explicit HoverThrustEstimator(
      const HoverThrustEstimatorParams& params = HoverThrustEstimatorParams{}) noexcept;

  /// Back to the configured vehicle (x = 1) with the initial uncertainty.
  void reset() noexcept;
  /// Grows the uncertainty over dt_s [s], clamped to [0, 0.1].
  void predict(double dt_s) noexcept;
  /// One measurement: the modelled thrust T_model [N], >= 0, and the specific force along the
  /// thrust axis s [m/s^2] (up positive: g in hover). Whether it was used (T_model high enough,
  /// finite).
  bool update(double model_thrust_n, double thrust_axis_specific_force_m_s2) noexcept;

  /// H: the collective that holds the vehicle up, in the controller's thrust [N].
  [[nodiscard]] double hoverThrustN() const noexcept { return params_.nominal_hover_n / x_; }
  /// H / H_nom [-], in [min_ratio, max_ratio]: the factor on the configured hover collective.
  [[nodiscard]] double ratio() const noexcept { return 1.0 / x_; }
  /// Standard deviation of the ratio [-] (first order).
  [[nodiscard]] double ratioStd() const noexcept;
  [[nodiscard]] const HoverThrustEstimatorParams& params() const noexcept { return params_; }

 private:
  HoverThrustEstimatorParams params_;
  double x_ = 1.0;          // s / (g T_model / H_nom)
  double variance_ = 0.0;   // P
  bool taken_off_ = false;  // T_model has reached takeoff_thrust_share of H since the reset
};

}  // namespace qrecover::estimation
