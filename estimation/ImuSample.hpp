#pragma once
// One IMU sample as the estimators see it: calibrated and rotated into the body frame.
//
// Frames (the whole project): world NED (x north, y east, z down), body FRD (x forward, y right,
// z down); attitudes are unit quaternions world_from_body (Hamilton, w x y z), as PX4.
#include <Eigen/Core>
#include <cstdint>

namespace qrecover::estimation {

struct ImuSample {
  std::int64_t time_ns = 0;  ///< when the sensor sampled it, on the loop's clock [ns]
  /// Specific force (acceleration minus gravity) in the body frame, at the IMU [m/s^2]. At rest
  /// and level it reads (0, 0, -9.81).
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();  ///< body rates [rad/s]
  bool accel_clipped = false;  ///< an axis sat at the end of the accelerometer's range
  bool gyro_clipped = false;   ///< an axis sat at the end of the gyroscope's range
};

}  // namespace qrecover::estimation
