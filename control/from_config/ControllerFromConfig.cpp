#include "control/from_config/ControllerFromConfig.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>

#include "can/dronecan/RawCommand.hpp"
#include "control/RecoveryAxisModel.hpp"

namespace qrecover::control {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

}  // namespace

AttitudeThrustConfig attitudeThrustConfigFrom(const config::Config& config) noexcept {
  AttitudeThrustConfig c =
      config.recovery.enabled ? defaultAttitudeThrustConfig() : baselineAttitudeThrustConfig();
  c.airframe.mass_kg = config.airframe.mass_kg;
  c.airframe.inertia_kg_m2 = {config.airframe.inertia_kg_m2[0], config.airframe.inertia_kg_m2[1],
                              config.airframe.inertia_kg_m2[2]};
  c.airframe.arm_length_m = config.airframe.arm_length_m;
  c.airframe.max_thrust_per_motor_n = config.airframe.max_thrust_per_motor_n;
  c.airframe.yaw_torque_per_thrust_m = config.airframe.yaw_torque_per_thrust_m;
  // The schema bounds idle_throttle to [0, 0.3]: the product fits int14 and the cast is exact.
  c.airframe.idle_raw = static_cast<std::int16_t>(
      std::lround(config.esc.idle_throttle * double{dronecan::RawCommand::kCommandMax}));
  const auto& n = config.control;
  for (ControlProfileParams* profile : {&c.normal, &c.recovery}) {
    profile->rate_gain_1_s = {n.rate_gain[0], n.rate_gain[1], n.rate_gain[2]};
  }
  c.normal.attitude_gain_1_s = {n.attitude_gain[0], n.attitude_gain[1], n.attitude_gain[2]};
  c.normal.rate_limit_rad_s = {n.rate_limit_deg_s[0] * kDegToRad, n.rate_limit_deg_s[1] * kDegToRad,
                               n.rate_limit_deg_s[2] * kDegToRad};
  c.normal.yaw_weight = n.yaw_weight;
  for (ControlProfileParams* profile : {&c.normal, &c.recovery}) {
    profile->rate_integral_gain_1_s2 = {n.rate_integral_gain[0], n.rate_integral_gain[1],
                                        n.rate_integral_gain[2]};
    profile->rate_integral_limit_n_m = {n.rate_integral_limit_n_m[0], n.rate_integral_limit_n_m[1],
                                        n.rate_integral_limit_n_m[2]};
  }
  if (config.recovery.enabled) {
    const auto& r = config.recovery;
    c.recovery.attitude_gain_1_s.x() = r.attitude_gain;
    c.recovery.attitude_gain_1_s.y() = r.attitude_gain;
    c.recovery.rate_limit_rad_s.x() = r.rate_limit_deg_s * kDegToRad;
    c.recovery.rate_limit_rad_s.y() = r.rate_limit_deg_s * kDegToRad;
    c.recovery.rate_gain_1_s.x() = r.rate_gain;
    c.recovery.rate_gain_1_s.y() = r.rate_gain;
  } else {
    c.recovery = c.normal;
  }
  return c;
}

RecoveryAxisModel recoveryAxisModel(const config::Config& config, int axis) {
  const AttitudeThrustConfig c = attitudeThrustConfigFrom(config);
  const auto i = static_cast<Eigen::Index>(axis);
  RecoveryAxisModel m;
  m.attitude_gain_1_s = c.recovery.attitude_gain_1_s(i);
  m.rate_gain_1_s = c.recovery.rate_gain_1_s(i);
  m.rate_limit_rad_s = c.recovery.rate_limit_rad_s(i);
  // The allocation's roll (or pitch) torque limit with the collective free to move
  // (ThrustAllocation.hpp): the four differentials +-tau/(4d) fit in [min, max] while
  // 2 |tau| / (4 d) <= max - min, d = l / sqrt(2), at the nominal voltage.
  const AttitudeThrustController controller(c);
  const ThrustLimits limits = controller.motorModel().limits(c.airframe.nominal_voltage_v);
  const double half_diagonal_m = c.airframe.arm_length_m / std::numbers::sqrt2;
  const double inertia = c.airframe.inertia_kg_m2(i);
  m.accel_limit_rad_s2 = 2.0 * half_diagonal_m * (limits.max_n - limits.min_n) / inertia;
  m.torque_error = config.reachability.torque_error;
  m.disturbance_accel_rad_s2 = config.reachability.disturbance_torque_n_m / inertia;
  // Held way while cos(tilt/2) < band (AttitudeController.hpp).
  m.hysteresis_tilt_rad = 2.0 * std::acos(c.sign_hysteresis);
  m.coast_s = std::max(config.airframe.motor_time_constant_up_s,
                       config.airframe.motor_time_constant_down_s);
  m.target_tilt_rad = config.recovery.target_tilt_deg * kDegToRad;
  m.target_rate_rad_s = config.recovery.target_rate_deg_s * kDegToRad;
  m.horizon_s = config.reachability.horizon_s;
  m.tilt_nodes = config.reachability.tilt_nodes;
  m.rate_nodes = config.reachability.rate_nodes;
  m.rate_max_rad_s = config.reachability.rate_max_deg_s * kDegToRad;
  return m;
}

std::vector<GuardParameter> recoveryGuardParameters(const config::Config& config) {
  const config::Airframe& a = config.airframe;
  const config::Reachability& r = config.reachability;
  const AttitudeThrustConfig c = attitudeThrustConfigFrom(config);
  return {
      {"guard.model_version", kRecoveryAxisModelVersion},
      {"recovery.attitude_gain", config.recovery.attitude_gain},
      {"recovery.rate_limit_deg_s", config.recovery.rate_limit_deg_s},
      {"recovery.target_tilt_deg", config.recovery.target_tilt_deg},
      {"recovery.target_rate_deg_s", config.recovery.target_rate_deg_s},
      {"recovery.rate_gain", config.recovery.rate_gain},
      {"controller.sign_hysteresis", c.sign_hysteresis},
      {"airframe.inertia_kg_m2[0]", a.inertia_kg_m2[0]},
      {"airframe.inertia_kg_m2[1]", a.inertia_kg_m2[1]},
      {"airframe.arm_length_m", a.arm_length_m},
      {"airframe.max_thrust_per_motor_n", a.max_thrust_per_motor_n},
      {"airframe.motor_time_constant_up_s", a.motor_time_constant_up_s},
      {"airframe.motor_time_constant_down_s", a.motor_time_constant_down_s},
      {"esc.idle_throttle", config.esc.idle_throttle},
      {"reachability.horizon_s", r.horizon_s},
      {"reachability.tilt_nodes", static_cast<double>(r.tilt_nodes)},
      {"reachability.rate_nodes", static_cast<double>(r.rate_nodes)},
      {"reachability.rate_max_deg_s", r.rate_max_deg_s},
      {"reachability.torque_error", r.torque_error},
      {"reachability.disturbance_torque_n_m", r.disturbance_torque_n_m},
  };
}

}  // namespace qrecover::control
