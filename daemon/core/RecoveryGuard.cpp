#include "daemon/core/RecoveryGuard.hpp"

#include <cmath>
#include <numbers>

#include "config/BoundedFile.hpp"
#include "daemon/core/LoopCore.hpp"

namespace qrecover::daemon {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;
// Bumped whenever the per-axis model (tools/reach/systems/RecoveryAxis.hpp) changes meaning, so
// that a table of an older model is refused.
constexpr double kModelVersion = 1.0;

}  // namespace

RecoveryAxisModel recoveryAxisModel(const config::Config& config, int axis) {
  const LoopCoreConfig core = loopCoreConfigFrom(config);
  const control::AttitudeThrustConfig& c = core.controller;
  const auto i = static_cast<Eigen::Index>(axis);
  RecoveryAxisModel m;
  m.attitude_gain_1_s = c.recovery.attitude_gain_1_s(i);
  m.rate_gain_1_s = c.recovery.rate_gain_1_s(i);
  m.rate_limit_rad_s = c.recovery.rate_limit_rad_s(i);
  // The allocation's roll (or pitch) torque limit with the collective free to move
  // (ThrustAllocation.hpp): the four differentials +-tau/(4d) fit in [min, max] while
  // 2 |tau| / (4 d) <= max - min, d = l / sqrt(2), at the nominal voltage.
  const control::AttitudeThrustController controller(c);
  const control::ThrustLimits limits = controller.motorModel().limits(c.airframe.nominal_voltage_v);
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

std::vector<control::GuardParameter> recoveryGuardParameters(const config::Config& config) {
  const config::Airframe& a = config.airframe;
  const config::Reachability& r = config.reachability;
  const control::AttitudeThrustConfig c = loopCoreConfigFrom(config).controller;
  return {
      {"guard.model_version", kModelVersion},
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

std::filesystem::path guardTablePath(const config::Config& config,
                                     const std::filesystem::path& config_file) {
  const std::filesystem::path table(config.reachability.guard_table);
  return table.is_absolute() ? table : config_file.parent_path() / table;
}

RecoveryGuardLoad loadRecoveryGuard(const config::Config& config,
                                    const std::filesystem::path& config_file) {
  RecoveryGuardLoad load;
  const std::filesystem::path path = guardTablePath(config, config_file);
  std::string error;
  const std::optional<std::string> bytes =
      config::readBoundedRegularFile(path, kMaxGuardTableBytes, error);
  if (!bytes) {
    load.error = "guard table " + path.string() + ": " + error;
    return load;
  }
  const auto* first = reinterpret_cast<const std::byte*>(bytes->data());
  const std::vector<control::GuardParameter> expected = recoveryGuardParameters(config);
  auto table = control::GuardTable::parse(std::span<const std::byte>(first, bytes->size()),
                                          expected, path.string(), &load.error);
  if (table) {
    load.table = std::make_unique<control::GuardTable>(std::move(*table));
  }
  return load;
}

StartGuardLoad loadStartGuard(const config::Config& config,
                              const std::filesystem::path& config_file) {
  if (!config.recovery.enabled) {
    return {};  // the baseline flies without a table
  }
  RecoveryGuardLoad load = loadRecoveryGuard(config, config_file);
  if (!load.table) {
    return {.table = nullptr,
            .error = config_file.string() + ": reachability.guard_table = \"" +
                     config.reachability.guard_table + "\": " + load.error};
  }
  return {.table = std::move(load.table), .error = {}};
}

}  // namespace qrecover::daemon
