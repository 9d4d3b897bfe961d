#pragma once
// One tilt axis (roll or pitch) of the vehicle under the shipped recovery controller, closed
// loop, in the guard's tilt coordinates (control::tiltCoordinates; docs/REACHABILITY.md):
//   theta' = omega
//   omega' = a_c(theta, omega) + e(theta, omega) d1 + h(theta) d2,   |d1|, |d2| <= 1
// with the controller's commanded angular acceleration (eq. 15 then eq. 17 divided by J; the
// gyroscopic term of eq. 17 cancels the plant's, so it drops out per axis)
//   omega_des = clamp(-2 k sin(theta/2), -rate_limit, rate_limit)
//   a_c       = clamp(k_r (omega_des - omega), -accel_limit, accel_limit)
// accel_limit = torque limit / J of the axis (the allocation's roll/pitch differential over the
// idle floor to full thrust). The disturbance has no control to fight: the controller is fixed,
// the disturbance maximises.
//   e = disturbance_accel + torque_error |a_c|: torque model error (thrust map, inertia, the
//       motor lag's phase after the first torque rise, cross-axis coupling) and a torque
//       bound on top;
//   h: inside the sign hysteresis band (|theta| > hysteresis_tilt, near upside down) the
//       controller holds the way it turned before, which this model does not know: omega_des
//       is then either +-2 k sin(|theta|/2), chosen by the disturbance (centre 0, h its half
//       range times k_r).
// The first torque rise from the equal idling thrusts (motor lag) is not in here: the guard
// table evaluates this set after a coast of the lag's time constant (tools/reach).
//
// The offline solver (tools/reach/systems/RecoveryAxis.hpp) computes the capture set of this
// model and the daemon refuses a table of another model: kRecoveryAxisModelVersion, recorded in
// every table, is the last of kRecoveryAxisModelRevisions, each with the fingerprint of the model
// it names (tests/control/RecoveryAxisModelTest.cpp evaluates the model and fails when the
// fingerprint is not the last revision's: a changed model needs a new revision).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace qrecover::control {

/// The per-axis closed loop's constants, in SI units (rad, s).
struct RecoveryAxisParams {
  double attitude_gain_1_s = 8.0;       ///< k, eq. 15 [1/s]
  double rate_gain_1_s = 20.0;          ///< k_r, eq. 17 [1/s]
  double rate_limit_rad_s = 17.4533;    ///< omega_des limit [rad/s]
  double accel_limit_rad_s2 = 1095.0;   ///< torque limit / J [rad/s^2]
  double torque_error = 0.3;            ///< relative [-]
  double disturbance_accel_rad_s2 = 0;  ///< torque bound / J [rad/s^2]
  double hysteresis_tilt_rad = 2.94;    ///< 2 acos(band): the band starts here [rad]
};

/// The model's right-hand side: omega' = acceleration + gains[0] d1 + gains[1] d2.
template <class Real>
class RecoveryAxisDynamics {
 public:
  explicit RecoveryAxisDynamics(const RecoveryAxisParams& params)
      : k_(static_cast<Real>(params.attitude_gain_1_s)),
        kr_(static_cast<Real>(params.rate_gain_1_s)),
        rate_limit_(static_cast<Real>(params.rate_limit_rad_s)),
        accel_limit_(static_cast<Real>(params.accel_limit_rad_s2)),
        torque_error_(static_cast<Real>(params.torque_error)),
        disturbance_(static_cast<Real>(params.disturbance_accel_rad_s2)),
        band_tilt_(static_cast<Real>(params.hysteresis_tilt_rad)) {}

  /// The controller's commanded angular acceleration a_c at (theta, omega), outside the band.
  [[nodiscard]] Real commandedAcceleration(Real theta, Real omega) const {
    const Real rate_des =
        std::clamp(Real(-2) * k_ * std::sin(theta / Real(2)), -rate_limit_, rate_limit_);
    return std::clamp(kr_ * (rate_des - omega), -accel_limit_, accel_limit_);
  }

  /// omega' without the disturbance; inside the band the held way's centre (a zero setpoint).
  [[nodiscard]] Real acceleration(Real theta, Real omega) const {
    if (inBand(theta)) {
      return std::clamp(-kr_ * omega, -accel_limit_, accel_limit_);
    }
    return commandedAcceleration(theta, omega);
  }

  /// The gains of d1 (e: the torque error and bound) and d2 (h: the held way in the band).
  [[nodiscard]] std::array<Real, 2> disturbanceGains(Real theta, Real omega) const {
    const Real held = inBand(theta) ? heldHalfRange(theta) : Real(0);
    const Real base = inBand(theta) ? kr_ * std::abs(omega) : std::abs(acceleration(theta, omega));
    return {disturbance_ + torque_error_ * (base + held), held};
  }

 private:
  [[nodiscard]] bool inBand(Real theta) const { return std::abs(theta) > band_tilt_; }
  /// k_r times the held rate setpoint's magnitude inside the band.
  [[nodiscard]] Real heldHalfRange(Real theta) const {
    return kr_ * std::min(Real(2) * k_ * std::abs(std::sin(theta / Real(2))), rate_limit_);
  }

  Real k_;
  Real kr_;
  Real rate_limit_;
  Real accel_limit_;
  Real torque_error_;
  Real disturbance_;
  Real band_tilt_;
};

/// One meaning of the model: its version (recorded in every guard table) and the fingerprint of
/// the model under that version (RecoveryAxisModelTest: the model on fixed states).
struct RecoveryAxisModelRevision {
  double version = 0.0;
  std::uint64_t fingerprint = 0;
};

/// Every revision, oldest first; a change of the model appends one, never edits one.
inline constexpr std::array kRecoveryAxisModelRevisions = {
    RecoveryAxisModelRevision{.version = 1.0, .fingerprint = 0xcabf3e0cb992ae9dULL},
};

/// The model's version: a table computed for another is refused (daemon/core/RecoveryGuard).
inline constexpr double kRecoveryAxisModelVersion = kRecoveryAxisModelRevisions.back().version;

}  // namespace qrecover::control
