#include "tools/plant/Quadrotor.hpp"

#include <cmath>
#include <utility>

namespace qrecover::plant {

Quadrotor::Quadrotor(const QuadrotorParams& params, Scene scene)
    : params_(params),
      inertia_inverse_(params.mass.inertia_kg_m2.inverse()),
      motors_{Motor(params.motor), Motor(params.motor), Motor(params.motor), Motor(params.motor)},
      battery_(params.battery),
      contact_model_(params.contact,
                     vehicleContactFeatures(params.motor, params.contact, params.cg_offset_body_m),
                     std::move(scene)) {
  for (std::size_t i = 0; i < 4; ++i) {
    motors_[i].setThrustScale(params.motor_thrust_scale[i]);
    motor_arms_[i] = motorPositionBody(params.motor, static_cast<int>(i)) - params.cg_offset_body_m;
  }
}

void Quadrotor::setMotorThrustScale(int index, double scale) {
  motors_.at(static_cast<std::size_t>(index)).setThrustScale(scale);
}

void Quadrotor::setMotorCommands(const std::array<double, 4>& command_0_1) {
  for (std::size_t i = 0; i < 4; ++i) {
    motors_[i].setCommand(command_0_1[i]);
  }
}

void Quadrotor::setMotorSpeedsRadS(const std::array<double, 4>& speed_rad_s) {
  std::array<double, 4> ratio{};
  for (std::size_t i = 0; i < 4; ++i) {
    motors_[i].setSpeedRadS(speed_rad_s[i]);
    ratio[i] = motors_[i].speedRadS() / params_.motor.maxSpeedRadS();
  }
  battery_.updateLoad(ratio);
}

void Quadrotor::setPrescribedMotion(const PrescribedMotion* motion) {
  motion_ = motion;
  if (motion_ != nullptr) {
    const KinematicSample s = motion_->at(time_s_);
    state_ = s.state;
    prescribed_acceleration_ = {s.accel_world_m_s2, s.angular_accel_body_rad_s2};
  }
}

RigidBodyDerivative Quadrotor::derivative(const RigidBodyState& state,
                                          const std::array<double, 4>& speed_rad_s) const {
  Wrench total;
  if (params_.gravity_enabled) {
    total.force_world_n.z() += params_.mass.mass_kg * params_.gravity_m_s2;  // eq. 7
  }
  if (params_.motors_enabled) {
    Eigen::Vector3d force_body = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) {
      const double thrust =
          motors_[static_cast<std::size_t>(i)].thrustAt(speed_rad_s[static_cast<std::size_t>(i)]);
      const Eigen::Vector3d f(0.0, 0.0, -thrust);  // along body -z at the motor
      force_body += f;
      total.torque_body_n_m += motor_arms_[static_cast<std::size_t>(i)].cross(f);
      total.torque_body_n_m.z() +=
          motorSpinSign(i) * params_.motor.yaw_moment_coefficient_m * thrust;
    }
    total.force_world_n += state.q_world_from_body * force_body;
  }
  if (params_.drag_enabled) {
    const Wrench drag = dragWrench(params_.drag, state);
    total.force_world_n += drag.force_world_n;
    total.torque_body_n_m += drag.torque_body_n_m;
    const Wrench rotor = rotorDragWrench(params_.drag, params_.motor, state, speed_rad_s);
    total.force_world_n += rotor.force_world_n;
    total.torque_body_n_m += rotor.torque_body_n_m;
  }
  if (params_.contact_enabled) {
    const ContactReport c = contact_model_.evaluate(state);
    total.force_world_n += c.wrench.force_world_n;
    total.torque_body_n_m += c.wrench.torque_body_n_m;
  }
  return rigidBodyDerivative(params_.mass, inertia_inverse_, state, total);
}

void Quadrotor::substep(double h_s) {
  std::array<double, 4> w0{};
  std::array<double, 4> w1{};
  std::array<double, 4> ratio{};
  const double voltage = battery_.voltageV();
  for (std::size_t i = 0; i < 4; ++i) {
    w0[i] = motors_[i].speedRadS();
    motors_[i].step(h_s, voltage);
    w1[i] = motors_[i].speedRadS();
  }
  battery_.step(h_s);
  if (motion_ == nullptr) {
    state_ = rk4Step(state_, h_s, [&](double c, const RigidBodyState& s) {
      std::array<double, 4> w{};
      for (std::size_t i = 0; i < 4; ++i) {
        w[i] = w0[i] + c * (w1[i] - w0[i]);
      }
      return derivative(s, w);
    });
    if (params_.contact_enabled) {
      contact_model_.updateEpisodes(state_);
    }
  }
  time_s_ += h_s;
  for (std::size_t i = 0; i < 4; ++i) {
    ratio[i] = w1[i] / params_.motor.maxSpeedRadS();
  }
  battery_.updateLoad(ratio);
}

void Quadrotor::advance(double dt_s) {
  if (!(dt_s > 0.0)) {
    return;
  }
  const double count = std::ceil(dt_s / params_.max_substep_s - 1e-9);
  const int n = count < 1.0 ? 1 : static_cast<int>(count);
  const double h = dt_s / static_cast<double>(n);
  const double start_s = time_s_;
  const RigidBodyState start = state_;
  for (int k = 0; k < n; ++k) {
    substep(h);
  }
  time_s_ = start_s + dt_s;  // no round-off drift from the sum of sub-steps
  noteMeanAcceleration(start, dt_s);
  if (motion_ != nullptr) {
    const KinematicSample s = motion_->at(time_s_);
    state_ = s.state;
    prescribed_acceleration_ = {s.accel_world_m_s2, s.angular_accel_body_rad_s2};
    contact_ = ContactReport{};
  } else if (params_.contact_enabled) {
    contact_ = contact_model_.evaluate(state_);
  }
}

std::array<double, 4> Quadrotor::motorSpeedsRadS() const {
  return {motors_[0].speedRadS(), motors_[1].speedRadS(), motors_[2].speedRadS(),
          motors_[3].speedRadS()};
}

std::array<double, 4> Quadrotor::motorSpeedsRpm() const {
  return {motors_[0].speedRpm(), motors_[1].speedRpm(), motors_[2].speedRpm(),
          motors_[3].speedRpm()};
}

std::array<double, 4> Quadrotor::motorPhasesRad() const {
  return {motors_[0].phaseRad(), motors_[1].phaseRad(), motors_[2].phaseRad(),
          motors_[3].phaseRad()};
}

std::array<double, 4> Quadrotor::motorCommands() const {
  return {motors_[0].command(), motors_[1].command(), motors_[2].command(), motors_[3].command()};
}

Acceleration Quadrotor::acceleration() const {
  if (motion_ != nullptr) {
    return prescribed_acceleration_;
  }
  const RigidBodyDerivative d = derivative(state_, motorSpeedsRadS());
  return {d.accel_m_s2, d.angular_accel_rad_s2};
}

void Quadrotor::noteMeanAcceleration(const RigidBodyState& start, double dt_s) {
  if (motion_ != nullptr) {
    mean_acceleration_.reset();
    return;
  }
  mean_acceleration_ = Acceleration{(state_.velocity_m_s - start.velocity_m_s) / dt_s,
                                    (state_.rate_rad_s - start.rate_rad_s) / dt_s};
}

Acceleration Quadrotor::meanAcceleration() const {
  return mean_acceleration_.has_value() && motion_ == nullptr ? *mean_acceleration_
                                                              : acceleration();
}

double hoverCommand(const QuadrotorParams& params, double battery_voltage_v) {
  return hoverCommand(params.motor, params.mass.mass_kg, params.gravity_m_s2, battery_voltage_v);
}

double Quadrotor::hoverCommand() const {
  return plant::hoverCommand(params_.motor, params_.mass.mass_kg, params_.gravity_m_s2,
                             battery_.voltageV());
}

}  // namespace qrecover::plant
