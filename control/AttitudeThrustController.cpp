#include "control/AttitudeThrustController.hpp"

#include <numbers>

namespace qrecover::control {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

int signOf(double value) {
  return (value > 0.0) - (value < 0.0);
}

RateControllerParams rateParams(const AttitudeThrustConfig& config,
                                const ControlProfileParams& profile) {
  RateControllerParams params;
  params.rate_gain_1_s = profile.rate_gain_1_s;
  params.integral_gain_1_s2 = profile.rate_integral_gain_1_s2;
  params.integral_limit_n_m = profile.rate_integral_limit_n_m;
  params.integrate = profile.rate_integral_learns;
  params.inertia_kg_m2 = config.airframe.inertia_kg_m2.asDiagonal();
  return params;
}

/// The integral as shipped (docs/VEHICLE.md §10): learnt in both profiles, and only within the
/// tilt-error gate, so a tumble's large errors do not reach it. RECOVERY learns too, once the
/// loop core lets it (after the righting's transient): a vehicle
/// whose imbalance NORMAL had no time to learn (a hit soon after take-off, a propeller chipped in
/// the hit) otherwise levels only to the tilt the imbalance leaves, outside the target set, and
/// never gets back to NORMAL to learn it there.
void setShippedIntegral(AttitudeThrustConfig& config) {
  for (ControlProfileParams* profile : {&config.normal, &config.recovery}) {
    profile->rate_integral_gain_1_s2 = kShippedRateIntegralGain_1_s2;
    profile->rate_integral_learns = true;
  }
}

MotorModelParams motorParams(const ControlAirframe& airframe) {
  MotorModelParams params;
  params.max_thrust_n = airframe.max_thrust_per_motor_n;
  params.nominal_voltage_v = airframe.nominal_voltage_v;
  params.idle_raw = airframe.idle_raw;
  return params;
}

}  // namespace

AttitudeThrustConfig defaultAttitudeThrustConfig() {
  AttitudeThrustConfig config;
  // NORMAL: PX4's gains and limits.
  config.normal.rate_limit_rad_s = Eigen::Vector3d(220.0, 220.0, 200.0) * kDegToRad;
  config.normal.allow_collective_increase = true;
  config.normal.cut_collective_when_inverted = false;
  setShippedIntegral(config);
  // RECOVERY: faster attitude loop and 1000 deg/s roll/pitch, so a 180 deg error is taken at the
  // 1000 deg/s limit (2 k = 32 rad/s) instead of crawling at 220 deg/s; the collective rises for
  // torque room (at the idle floor there is none otherwise) and is cut while inverted. Roll and
  // pitch rate gain 40 (k / k_r = 0.4 as with 8 and 20): the rate error has to fall from the
  // limit to the target's 15 deg/s within a 0.3 s flip, as exp(-k_r t) at best.
  config.recovery.attitude_gain_1_s = Eigen::Vector3d(16.0, 16.0, 2.8);
  config.recovery.rate_gain_1_s = Eigen::Vector3d(40.0, 40.0, 10.0);
  // Level first, heading never: the recovery target set constrains tilt and roll/pitch rates
  // only, and turning back to a heading after an impact spun the vehicle would add up to 180 deg
  // of yaw (with little yaw authority near the idle floor). The yaw rate is only damped to zero;
  // NORMAL restores the heading afterwards.
  config.recovery.yaw_weight = 0.0;
  config.recovery.rate_limit_rad_s = Eigen::Vector3d(1000.0, 1000.0, 200.0) * kDegToRad;
  config.recovery.allow_collective_increase = true;
  config.recovery.cut_collective_when_inverted = true;
  return config;
}

AttitudeThrustConfig baselineAttitudeThrustConfig() {
  AttitudeThrustConfig config;
  config.normal.rate_limit_rad_s = Eigen::Vector3d(220.0, 220.0, 200.0) * kDegToRad;
  config.normal.allow_collective_increase = false;
  config.normal.cut_collective_when_inverted = false;
  setShippedIntegral(config);
  config.recovery = config.normal;
  config.recovery.rate_integral_learns = false;
  return config;
}

AttitudeThrustController::AttitudeThrustController(const AttitudeThrustConfig& config)
    : config_(config),
      allocator_(
          MixerGeometry{config.airframe.arm_length_m, config.airframe.yaw_torque_per_thrust_m}),
      motor_model_(motorParams(config.airframe)) {
  attitude_.setSignHysteresis(config_.sign_hysteresis);
  applyProfile(ControlProfile::kNormal);
}

void AttitudeThrustController::applyProfile(ControlProfile profile) {
  const ControlProfileParams& p =
      profile == ControlProfile::kRecovery ? config_.recovery : config_.normal;
  attitude_.setProportionalGain(p.attitude_gain_1_s, p.yaw_weight);
  attitude_.setRateLimit(p.rate_limit_rad_s);
  // Keeps the integral: a profile switch alone is no reason to drop it.
  rate_.setParams(rateParams(config_, p));
  profile_ = profile;
}

void AttitudeThrustController::reset() {
  attitude_.resetMemory();
  last_saturation_ = {0, 0, 0};
}

void AttitudeThrustController::resetIntegral() {
  reset();
  rate_.resetIntegral();
}

ControlOutput AttitudeThrustController::step(const ControlInput& input) {
  if (input.profile != profile_) {
    applyProfile(input.profile);
  }
  const ControlProfileParams& p =
      profile_ == ControlProfile::kRecovery ? config_.recovery : config_.normal;
  ControlOutput out;

  attitude_.setAttitudeSetpoint(input.q_setpoint);
  out.rate_setpoint_rad_s = attitude_.update(input.q_world_from_body);
  out.attitude = attitude_.lastTerms();

  rate_.setIntegrating(p.rate_integral_learns && input.integral_may_learn &&
                       out.attitude.tilt_rad <= p.rate_integral_max_tilt_error_rad);
  out.rate = rate_.update(out.rate_setpoint_rad_s, input.rate_rad_s, input.dt_s, last_saturation_);
  out.torque_setpoint_n_m = out.rate.torque_n_m;

  out.voltage_used_v = motor_model_.usableVoltage(input.battery_voltage_v);
  const ThrustLimits limits = motor_model_.limits(out.voltage_used_v);
  out.collective_setpoint_n = input.collective_thrust_n;
  if (p.cut_collective_when_inverted) {
    out.collective_setpoint_n = recoveryCollective(p.collective, input.collective_thrust_n,
                                                   4.0 * limits.min_n, input.q_world_from_body);
  }

  const AllocationResult allocation = allocator_.allocate(
      out.torque_setpoint_n_m, out.collective_setpoint_n, limits, p.allow_collective_increase);
  out.thrust_n = allocation.thrust_n;
  out.torque_allocated_n_m = allocation.torque_n_m;
  out.collective_allocated_n = allocation.collective_n;
  out.allocation = allocation.status;
  const std::array<bool, 3> saturated = allocation.status.axisSaturated();
  for (std::size_t i = 0; i < 3; ++i) {
    last_saturation_.at(i) =
        saturated.at(i) ? signOf(out.torque_setpoint_n_m(static_cast<Eigen::Index>(i))) : 0;
  }

  for (std::size_t i = 0; i < 4; ++i) {
    out.command_0_1.at(i) = motor_model_.commandFor(out.thrust_n.at(i), out.voltage_used_v);
    out.raw_command.at(i) = motor_model_.rawCommand(out.command_0_1.at(i));
  }
  return out;
}

}  // namespace qrecover::control
