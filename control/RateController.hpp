#pragma once
// The rate controller of the paper (§4.2, eq. 17):
//   tau_des = J (k_r (.) (omega_des - omega)) + omega x J omega + tau_i
// with an integral tau_i' = J (k_i (.) (omega_des - omega)) that takes up what the model leaves
// out (a weak motor, a centre of gravity off the mixer's centre). Its anti-windup, as PX4's
// src/lib/rate_control: each axis's integral is clamped to a limit; it does not grow further in
// the direction the allocation could not deliver at the previous step (the other direction still
// unwinds it); and its rate is scaled by max(0, 1 - (e / 400 deg/s)^2), so that the large errors
// of a flip or a tumble (transients, not a bias) integrate little. eq. 17 uses the integral of the
// previous step (the new error enters through the proportional term). The paper has no
// integral: k_i = 0 by default here; the shipped profiles set it. Pure: no I/O, no clock (the
// step is passed in), no allocation.
#include <Eigen/Core>
#include <array>
#include <numbers>

namespace qrecover::control {

struct RateControllerParams {
  /// Rate gain k_r per body axis (roll, pitch, yaw) [1/s], each in (0, 100]: the rate error
  /// decays as exp(-k_r t) while the torque is not saturated. 20/s is twice the inverse of the
  /// 25 ms motor lag (docs/REFERENCE.md §1) apart: damping about 0.7 with that lag.
  Eigen::Vector3d rate_gain_1_s{20.0, 20.0, 10.0};
  /// Integral gain k_i per axis [1/s^2], each in [0, 1000]; 0 = no integral (eq. 17).
  Eigen::Vector3d integral_gain_1_s2 = Eigen::Vector3d::Zero();
  /// Limit of |tau_i| per axis [N m], each >= 0.
  Eigen::Vector3d integral_limit_n_m{0.05, 0.05, 0.02};
  /// Rate error at which the integration rate falls to zero [rad/s], > 0 (PX4: 400 deg/s).
  double integral_fade_rate_rad_s = 400.0 * std::numbers::pi / 180.0;
  /// false: the integral is held (neither grows nor resets), e.g. in a transient.
  bool integrate = true;
  /// Body inertia J [kg m^2], symmetric positive definite (paper airframe by default).
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Vector3d(2.4e-3, 2.4e-3, 3.8e-3).asDiagonal();
};

/// What one update computed.
struct RateControlTerms {
  Eigen::Vector3d torque_n_m = Eigen::Vector3d::Zero();      ///< tau_des [N m], body
  Eigen::Vector3d integral_n_m = Eigen::Vector3d::Zero();    ///< tau_i after the update [N m]
  std::array<bool, 3> integral_frozen{false, false, false};  ///< per axis: not integrated
};

class RateController {
 public:
  explicit RateController(const RateControllerParams& params = RateControllerParams{})
      : params_(params) {}

  void setParams(const RateControllerParams& params) { params_ = params; }
  /// Whether the next updates learn (params.integrate), without touching the rest.
  void setIntegrating(bool integrate) { params_.integrate = integrate; }
  [[nodiscard]] const RateControllerParams& params() const { return params_; }

  /// eq. 17. rate_setpoint and rate in body axes [rad/s]; dt_s the time since the previous update
  /// [s], in [0, 0.1] (only the integral uses it); saturation: per axis (roll, pitch, yaw) the
  /// direction the allocation of the previous step could not deliver: +1 more positive torque,
  /// -1 more negative, 0 none (that axis's integral does not grow that way).
  RateControlTerms update(const Eigen::Vector3d& rate_setpoint_rad_s,
                          const Eigen::Vector3d& rate_rad_s, double dt_s,
                          const std::array<int, 3>& saturation);

  /// Zeroes the integral (disarmed, on the ground, a new flight).
  void resetIntegral() { integral_n_m_.setZero(); }
  [[nodiscard]] const Eigen::Vector3d& integral() const { return integral_n_m_; }

 private:
  /// The rate error one axis integrates: faded with its size, 0 toward a saturated direction.
  [[nodiscard]] double integratedError(double rate_error, int saturation) const;

  RateControllerParams params_;
  Eigen::Vector3d integral_n_m_ = Eigen::Vector3d::Zero();
};

}  // namespace qrecover::control
