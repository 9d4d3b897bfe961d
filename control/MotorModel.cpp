#include "control/MotorModel.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover::control {

double MotorModel::usableVoltage(double battery_voltage_v) const {
  // NaN fails the comparison too and falls back to nominal.
  if (!(battery_voltage_v >= params_.min_voltage_v)) {
    return params_.nominal_voltage_v;
  }
  return std::min(battery_voltage_v, params_.max_voltage_v);
}

double MotorModel::idleCommand() const {
  return static_cast<double>(params_.idle_raw) / static_cast<double>(params_.full_scale_raw);
}

double MotorModel::thrustAt(double command_0_1, double battery_voltage_v) const {
  const double speed_fraction = std::clamp(command_0_1, 0.0, 1.0) *
                                usableVoltage(battery_voltage_v) / params_.nominal_voltage_v;
  return params_.max_thrust_n * speed_fraction * speed_fraction;
}

ThrustLimits MotorModel::limits(double battery_voltage_v) const {
  return {thrustAt(idleCommand(), battery_voltage_v), thrustAt(1.0, battery_voltage_v)};
}

double MotorModel::commandFor(double thrust_n, double battery_voltage_v) const {
  const double command = std::sqrt(std::max(thrust_n, 0.0) / params_.max_thrust_n) *
                         params_.nominal_voltage_v / usableVoltage(battery_voltage_v);
  return std::clamp(command, idleCommand(), 1.0);
}

std::int16_t MotorModel::rawCommand(double command_0_1) const {
  const double raw =
      std::round(std::clamp(command_0_1, 0.0, 1.0) * static_cast<double>(params_.full_scale_raw));
  return std::clamp(static_cast<std::int16_t>(raw), params_.idle_raw, params_.full_scale_raw);
}

}  // namespace qrecover::control
