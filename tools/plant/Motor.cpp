#include "tools/plant/Motor.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover::plant {

Eigen::Vector3d motorPositionBody(const MotorParams& params, int index) {
  const double a = params.arm_length_m / std::sqrt(2.0);
  static constexpr std::array<double, 4> kX{+1.0, -1.0, +1.0, -1.0};
  static constexpr std::array<double, 4> kY{+1.0, -1.0, -1.0, +1.0};
  const auto i = static_cast<std::size_t>(index);
  return {kX.at(i) * a, kY.at(i) * a, params.rotor_plane_z_m};
}

double motorSpinSign(int index) {
  return index < 2 ? 1.0 : -1.0;
}

void Motor::setCommand(double command_0_1) {
  command_ = std::clamp(command_0_1, 0.0, 1.0);
}

double Motor::targetSpeedRadS(double battery_voltage_v) const {
  return command_ * params_.maxSpeedRadS() *
         (std::max(battery_voltage_v, 0.0) / params_.nominal_voltage_v);
}

void Motor::setSpeedRadS(double speed_rad_s) {
  speed_rad_s_ = std::max(speed_rad_s, 0.0);
  stopped_ = speed_rad_s_ <= 0.0;
  restart_elapsed_s_ = 0.0;
}

void Motor::step(double dt_s, double battery_voltage_v) {
  const double stop_speed = params_.stop_speed_rpm / kRpmPerRadS;
  const double target = targetSpeedRadS(battery_voltage_v);
  double remaining_s = dt_s;
  const double start_speed = speed_rad_s_;
  if (stopped_) {
    if (target < stop_speed) {
      restart_elapsed_s_ = 0.0;  // a start-up needs a command that can run the motor
      return;
    }
    restart_elapsed_s_ += dt_s;
    if (restart_elapsed_s_ < params_.restart_delay_s) {
      return;
    }
    // The start-up is over part-way through this step: the lag runs for the rest of it.
    remaining_s = std::min(dt_s, restart_elapsed_s_ - params_.restart_delay_s);
    stopped_ = false;
    restart_elapsed_s_ = 0.0;
  }
  const double tau =
      target > speed_rad_s_ ? params_.time_constant_up_s : params_.time_constant_down_s;
  speed_rad_s_ = target + (speed_rad_s_ - target) * std::exp(-remaining_s / tau);
  // The rotor angle advances with the trapezoidal mean speed of the step (the phase only drives
  // the vibration model; the sub-steps are far shorter than the lag).
  phase_rad_ = std::fmod(phase_rad_ + 0.5 * (start_speed + speed_rad_s_) * dt_s,
                         2.0 * 3.14159265358979323846);
  if (target < stop_speed && speed_rad_s_ < stop_speed) {
    speed_rad_s_ = 0.0;
    stopped_ = true;
  }
}

double hoverCommand(const MotorParams& params, double mass_kg, double gravity_m_s2,
                    double battery_voltage_v) {
  const double thrust_each = mass_kg * gravity_m_s2 / 4.0;
  const double speed = std::sqrt(thrust_each / params.thrustCoefficient());
  const double full = params.maxSpeedRadS() * battery_voltage_v / params.nominal_voltage_v;
  return std::clamp(speed / full, 0.0, 1.0);
}

}  // namespace qrecover::plant
