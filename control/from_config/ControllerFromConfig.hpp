#pragma once
// The controllers and the recovery guard's model as a config defines them, for every program that
// needs them without the loop core: the loop core's own configuration (loopCoreConfigFrom), the
// guard table's loader and the offline solver that writes the table (tools/reach). A layer above
// control/ and config/ (docs/ARCHITECTURE.md, "Layers"), as can/esc/EscLinkFromConfig is.
#include <vector>

#include "config/Config.hpp"
#include "control/AttitudeThrustController.hpp"
#include "control/GuardTable.hpp"

namespace qrecover::control {

/// The shipped profiles with the airframe and the gains of the config; the baseline (recovery
/// off) flies PX4-like limits in both profiles.
AttitudeThrustConfig attitudeThrustConfigFrom(const config::Config& config) noexcept;

/// One tilt axis under the recovery controller, in SI units (rad, s), as the loop core runs it
/// (the equations: control/RecoveryAxisModel.hpp).
struct RecoveryAxisModel {
  double attitude_gain_1_s = 0.0;         ///< k of eq. 15, recovery profile [1/s]
  double rate_gain_1_s = 0.0;             ///< k_r of eq. 17 [1/s]
  double rate_limit_rad_s = 0.0;          ///< recovery rate limit [rad/s]
  double accel_limit_rad_s2 = 0.0;        ///< roll/pitch torque limit over J [rad/s^2]
  double torque_error = 0.0;              ///< relative torque error bound [-]
  double disturbance_accel_rad_s2 = 0.0;  ///< torque disturbance bound over J [rad/s^2]
  double hysteresis_tilt_rad = 0.0;       ///< tilt above which the controller's way is held [rad]
  double coast_s = 0.0;          ///< the motor lag: the guard evaluates the set this much later [s]
  double target_tilt_rad = 0.0;  ///< recovery target set, tilt half width [rad]
  double target_rate_rad_s = 0.0;  ///< recovery target set, rate half width [rad/s]
  double horizon_s = 0.0;          ///< target reached within this, coast included [s]
  int tilt_nodes = 0;
  int rate_nodes = 0;
  double rate_max_rad_s = 0.0;  ///< the grid's rate axis is [-this, this] [rad/s]

  bool operator==(const RecoveryAxisModel&) const = default;
};

/// The model of axis 0 (roll) or 1 (pitch) for this config.
RecoveryAxisModel recoveryAxisModel(const config::Config& config, int axis);

/// The names and values a recovery guard table records and the loader compares: the model's
/// version (kRecoveryAxisModelVersion), the gains and airframe values of both axes' models
/// (config key names where there is one) and the [reachability] section.
std::vector<GuardParameter> recoveryGuardParameters(const config::Config& config);

}  // namespace qrecover::control
