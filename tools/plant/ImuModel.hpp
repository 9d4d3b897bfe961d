#pragma once
// An IMU (ICM-42688-P class) at its mounting point on the plant. Truth, in body axes at the
// sensor's lever arm r from the CG:
//   f = R^T (a_cg_world - g_world) + alpha x r + w x (w x r),   gyro = w,
// then rotated into sensor axes (sensor_from_body = body_from_sensor^T), and corrupted:
//   measured = (1 + scale_error) * truth + bias + vibration + white noise, clipped at the range.
// Vibration: each rotor's imbalance shakes the frame at its rotation frequency with an acceleration
// amplitude proportional to w^2 (radial, in the rotor plane, turning with the rotor's phase).
// White noise: std = density * sqrt(ODR / 2), the density over the Nyquist band of the samples.
// Deterministic given the seed (std::mt19937_64 owned by the model, no global state). Pure.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <random>

#include "tools/plant/RigidBody.hpp"

namespace qrecover::plant {

inline constexpr double kStandardGravity = 9.80665;  ///< [m/s^2]
inline constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

struct ImuParams {
  /// Rotation taking sensor-axis vectors to body axes (the mounting) [1], orthonormal.
  Eigen::Matrix3d body_from_sensor = Eigen::Matrix3d::Identity();
  Eigen::Vector3d lever_arm_body_m = Eigen::Vector3d::Zero();  ///< sensor position from the CG [m]
  double odr_hz = 1000.0;  ///< output data rate the noise is drawn for [Hz], [1000, 8000]
  /// ICM-42688-P datasheet: 2.8e-3 dps/sqrt(Hz) and 70 ug/sqrt(Hz).
  double gyro_noise_density_rad_s_rthz = 2.8e-3 * kDegToRad;
  double accel_noise_density_m_s2_rthz = 70e-6 * kStandardGravity;
  /// Constant biases, sensor axes. Defaults: 20 mg and 0.3 dps per axis, mixed signs (the
  /// datasheet's typical zero offsets after soldering are +-20 mg and +-0.5 dps).
  Eigen::Vector3d accel_bias_m_s2 = Eigen::Vector3d(0.02, -0.02, 0.02) * kStandardGravity;
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d(0.3, -0.3, 0.3) * kDegToRad;
  /// Scale error per axis [1] (0.005 = +0.5 %); datasheet sensitivity tolerance +-0.5 %.
  Eigen::Vector3d accel_scale_error = Eigen::Vector3d(0.003, -0.002, 0.004);
  Eigen::Vector3d gyro_scale_error = Eigen::Vector3d(-0.002, 0.003, 0.001);
  /// Vibration acceleration amplitude of one rotor at max speed [m/s^2]; scales with (w/w_max)^2
  /// (at hover, w/w_max = 0.28: 0.4 m/s^2 per rotor).
  double vibration_accel_m_s2_at_max_speed = 5.0;
  double max_speed_rad_s = 30'000.0 * 2.0 * 3.14159265358979323846 / 60.0;  ///< w_max [rad/s]
  double accel_range_m_s2 = 16.0 * kStandardGravity;                        ///< +-16 g full scale
  double gyro_range_rad_s = 2000.0 * kDegToRad;  ///< +-2000 dps full scale
  bool noise_enabled = true;                     ///< false: no white noise (tests)
};

/// One sample in sensor axes.
struct ImuMeasurement {
  std::int64_t time_ns = 0;                              ///< sample time on the caller's clock [ns]
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();  ///< measured specific force [m/s^2]
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();  ///< measured rate [rad/s]
  Eigen::Vector3d true_accel_m_s2 = Eigen::Vector3d::Zero();  ///< noiseless truth, sensor axes
  Eigen::Vector3d true_gyro_rad_s = Eigen::Vector3d::Zero();  ///< noiseless truth, sensor axes
  std::uint8_t accel_clipped_axes = 0;  ///< bit i set: axis i sat at the range end
  std::uint8_t gyro_clipped_axes = 0;   ///< bit i set: axis i sat at the range end
  [[nodiscard]] bool accelClipped() const { return accel_clipped_axes != 0; }
  [[nodiscard]] bool gyroClipped() const { return gyro_clipped_axes != 0; }
};

class ImuModel {
 public:
  ImuModel(const ImuParams& params, std::uint64_t seed);

  /// Measures at one instant: `accel_world_m_s2` of the CG and `angular_accel_body_rad_s2` at
  /// `state` (Quadrotor::acceleration()), motor speeds [rad/s] and rotor phases [rad].
  ImuMeasurement measure(std::int64_t time_ns, const RigidBodyState& state,
                         const Eigen::Vector3d& accel_world_m_s2,
                         const Eigen::Vector3d& angular_accel_body_rad_s2,
                         const std::array<double, 4>& motor_speed_rad_s,
                         const std::array<double, 4>& motor_phase_rad);

  /// Noiseless specific force at the sensor, body axes [m/s^2] (the formula above).
  [[nodiscard]] Eigen::Vector3d specificForceBody(
      const RigidBodyState& state, const Eigen::Vector3d& accel_world_m_s2,
      const Eigen::Vector3d& angular_accel_body_rad_s2) const;

  [[nodiscard]] const ImuParams& params() const { return params_; }

 private:
  ImuParams params_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace qrecover::plant
