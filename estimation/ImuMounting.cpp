#include "estimation/ImuMounting.hpp"

#include <Eigen/Geometry>
#include <numbers>

namespace qrecover::estimation {

Eigen::Matrix3d rotationFromRollPitchYawDeg(double roll_deg, double pitch_deg,
                                            double yaw_deg) noexcept {
  constexpr double kRadPerDeg = std::numbers::pi / 180.0;
  return (Eigen::AngleAxisd(yaw_deg * kRadPerDeg, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * kRadPerDeg, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * kRadPerDeg, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

ImuMounting::ImuMounting() noexcept
    : ImuMounting(Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()) {}

ImuMounting::ImuMounting(const ImuMountingConfig& config) noexcept
    : ImuMounting(rotationFromRollPitchYawDeg(config.roll_deg, config.pitch_deg, config.yaw_deg),
                  config.accel_offset_m_s2, config.accel_scale) {}

ImuMounting::ImuMounting(const Eigen::Matrix3d& body_from_sensor,
                         const Eigen::Vector3d& accel_offset_m_s2,
                         const Eigen::Vector3d& accel_scale) noexcept
    : body_from_sensor_(body_from_sensor),
      accel_offset_m_s2_(accel_offset_m_s2),
      accel_scale_(accel_scale) {}

ImuSample ImuMounting::toBodySample(std::int64_t time_ns, const Eigen::Vector3d& accel_sensor_m_s2,
                                    const Eigen::Vector3d& gyro_sensor_rad_s, bool accel_clipped,
                                    bool gyro_clipped) const noexcept {
  ImuSample sample;
  sample.time_ns = time_ns;
  // Offset and scale belong to the sensor's own axes, so they come before the rotation.
  sample.accel_m_s2 =
      body_from_sensor_ * accel_scale_.cwiseProduct(accel_sensor_m_s2 - accel_offset_m_s2_);
  sample.gyro_rad_s = body_from_sensor_ * gyro_sensor_rad_s;
  sample.accel_clipped = accel_clipped;
  sample.gyro_clipped = gyro_clipped;
  return sample;
}

Eigen::Vector3d specificForceAtCentreOfMass(const Eigen::Vector3d& accel_imu_m_s2,
                                            const Eigen::Vector3d& rate_rad_s,
                                            const Eigen::Vector3d& angular_accel_rad_s2,
                                            const Eigen::Vector3d& imu_position_m) noexcept {
  // Rigid-body kinematics: tangential alpha x r and centripetal w x (w x r) at the IMU.
  return accel_imu_m_s2 - angular_accel_rad_s2.cross(imu_position_m) -
         rate_rad_s.cross(rate_rad_s.cross(imu_position_m));
}

}  // namespace qrecover::estimation
