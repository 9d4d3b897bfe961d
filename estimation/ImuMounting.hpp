#pragma once
// From the sensor's axes to the body's: the mounting rotation and the accelerometer's offset and
// scale, applied to every raw sample before the estimators see it; and the lever arm from the IMU
// to the centre of mass for the collision detector.
//
// Conventions: body_from_sensor maps a vector in sensor axes to body FRD axes (v_body = R
// v_sensor), built from roll, pitch, yaw about body x, y, z in the order Rz(yaw) Ry(pitch)
// Rx(roll), as PX4's SENS_BOARD_ROT: a sensor yawed 90 deg has its x axis along body y; one mounted
// upside down is roll 180 deg.
//
// Pure: no I/O, no allocation.
#include <Eigen/Core>
#include <cstdint>

#include "estimation/ImuSample.hpp"

namespace qrecover::estimation {

/// Rz(yaw) Ry(pitch) Rx(roll); angles in degrees, any value.
Eigen::Matrix3d rotationFromRollPitchYawDeg(double roll_deg, double pitch_deg,
                                            double yaw_deg) noexcept;

struct ImuMountingConfig {
  /// The sensor's orientation in the body [deg], each in [-180, 180].
  double roll_deg = 0.0;
  double pitch_deg = 0.0;
  double yaw_deg = 0.0;
  /// Accelerometer zero offset, sensor axes [m/s^2], each in [-5, 5].
  Eigen::Vector3d accel_offset_m_s2 = Eigen::Vector3d::Zero();
  /// Accelerometer scale per sensor axis [1], each in [0.5, 1.5].
  Eigen::Vector3d accel_scale = Eigen::Vector3d::Ones();
};

class ImuMounting {
 public:
  ImuMounting() noexcept;
  explicit ImuMounting(const ImuMountingConfig& config) noexcept;
  ImuMounting(const Eigen::Matrix3d& body_from_sensor, const Eigen::Vector3d& accel_offset_m_s2,
              const Eigen::Vector3d& accel_scale) noexcept;

  /// One calibrated body-frame sample: f_body = R (scale .* (f_raw - offset)), w_body = R w_raw.
  /// The clipping flags pass through (clipping is a fact of the raw axes).
  ImuSample toBodySample(std::int64_t time_ns, const Eigen::Vector3d& accel_sensor_m_s2,
                         const Eigen::Vector3d& gyro_sensor_rad_s, bool accel_clipped,
                         bool gyro_clipped) const noexcept;

  const Eigen::Matrix3d& bodyFromSensor() const noexcept { return body_from_sensor_; }
  const Eigen::Vector3d& accelOffset() const noexcept { return accel_offset_m_s2_; }
  const Eigen::Vector3d& accelScale() const noexcept { return accel_scale_; }

 private:
  Eigen::Matrix3d body_from_sensor_;
  Eigen::Vector3d accel_offset_m_s2_;
  Eigen::Vector3d accel_scale_;
};

/// The specific force at the centre of mass from the one measured at the IMU, body axes [m/s^2]:
/// a rigid body's point at r reads f_cg + alpha x r + w x (w x r), so
/// f_cg = f_imu - alpha x r - w x (w x r).
/// rate_rad_s: body rate [rad/s]; angular_accel_rad_s2: its derivative [rad/s^2];
/// imu_position_m: the IMU's position from the centre of mass, body axes [m].
Eigen::Vector3d specificForceAtCentreOfMass(const Eigen::Vector3d& accel_imu_m_s2,
                                            const Eigen::Vector3d& rate_rad_s,
                                            const Eigen::Vector3d& angular_accel_rad_s2,
                                            const Eigen::Vector3d& imu_position_m) noexcept;

}  // namespace qrecover::estimation
