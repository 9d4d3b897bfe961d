#include "tools/plant/ImuModel.hpp"

#include <algorithm>
#include <cmath>

#include "tools/plant/Motor.hpp"

namespace qrecover::plant {

namespace {

// Clips each axis to +-range; returns the mask of the axes that sat at the end.
std::uint8_t clip(Eigen::Vector3d& v, double range) {
  std::uint8_t mask = 0;
  for (int i = 0; i < 3; ++i) {
    if (std::abs(v[i]) >= range) {
      v[i] = std::clamp(v[i], -range, range);
      mask = static_cast<std::uint8_t>(mask | (1U << static_cast<unsigned>(i)));
    }
  }
  return mask;
}

}  // namespace

ImuModel::ImuModel(const ImuParams& params, std::uint64_t seed) : params_(params), rng_(seed) {}

Eigen::Vector3d ImuModel::specificForceBody(
    const RigidBodyState& state, const Eigen::Vector3d& accel_world_m_s2,
    const Eigen::Vector3d& angular_accel_body_rad_s2) const {
  const Eigen::Vector3d g_world(0.0, 0.0, kStandardGravity);
  const Eigen::Vector3d& r = params_.lever_arm_body_m;
  const Eigen::Vector3d& w = state.rate_rad_s;
  return state.q_world_from_body.conjugate() * (accel_world_m_s2 - g_world) +
         angular_accel_body_rad_s2.cross(r) + w.cross(w.cross(r));
}

ImuMeasurement ImuModel::measure(std::int64_t time_ns, const RigidBodyState& state,
                                 const Eigen::Vector3d& accel_world_m_s2,
                                 const Eigen::Vector3d& angular_accel_body_rad_s2,
                                 const std::array<double, 4>& motor_speed_rad_s,
                                 const std::array<double, 4>& motor_phase_rad) {
  const Eigen::Matrix3d sensor_from_body = params_.body_from_sensor.transpose();
  ImuMeasurement m;
  m.time_ns = time_ns;
  m.true_accel_m_s2 =
      sensor_from_body * specificForceBody(state, accel_world_m_s2, angular_accel_body_rad_s2);
  m.true_gyro_rad_s = sensor_from_body * state.rate_rad_s;

  // Rotor-synchronous vibration, body axes: radial in the rotor plane, turning with each rotor.
  Eigen::Vector3d vibration_body = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 4; ++i) {
    const double ratio = motor_speed_rad_s[i] / params_.max_speed_rad_s;
    const double amplitude = params_.vibration_accel_m_s2_at_max_speed * ratio * ratio;
    const double spin = motorSpinSign(static_cast<int>(i));
    vibration_body += amplitude * Eigen::Vector3d(std::cos(motor_phase_rad[i]),
                                                  -spin * std::sin(motor_phase_rad[i]), 0.0);
  }

  const double noise_scale = std::sqrt(params_.odr_hz / 2.0);
  Eigen::Vector3d accel_noise = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_noise = Eigen::Vector3d::Zero();
  if (params_.noise_enabled) {
    for (int i = 0; i < 3; ++i) {
      accel_noise[i] = params_.accel_noise_density_m_s2_rthz * noise_scale * normal_(rng_);
      gyro_noise[i] = params_.gyro_noise_density_rad_s_rthz * noise_scale * normal_(rng_);
    }
  }
  const Eigen::Vector3d accel_scale = Eigen::Vector3d::Ones() + params_.accel_scale_error;
  const Eigen::Vector3d gyro_scale = Eigen::Vector3d::Ones() + params_.gyro_scale_error;
  m.accel_m_s2 = accel_scale.cwiseProduct(m.true_accel_m_s2 + sensor_from_body * vibration_body) +
                 params_.accel_bias_m_s2 + accel_noise;
  m.gyro_rad_s = gyro_scale.cwiseProduct(m.true_gyro_rad_s) + params_.gyro_bias_rad_s + gyro_noise;
  m.accel_clipped_axes = clip(m.accel_m_s2, params_.accel_range_m_s2);
  m.gyro_clipped_axes = clip(m.gyro_rad_s, params_.gyro_range_rad_s);
  return m;
}

}  // namespace qrecover::plant
