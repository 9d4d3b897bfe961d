#pragma once
// Synthetic IMU samples for the estimator tests: an ideal rigid body (attitude, body rate, world
// acceleration of the IMU) turned into what a body-frame IMU reads, plus gyro bias and Gaussian
// noise from a seeded generator (deterministic for a given seed).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

#include "estimation/AttitudeEstimator.hpp"
#include "estimation/ImuSample.hpp"

namespace qrecover::estimation::test {

inline constexpr double kDeg = std::numbers::pi / 180.0;
inline const Eigen::Vector3d kGravityWorld(0.0, 0.0, kGravity_m_s2);

/// Rz(yaw) Ry(pitch) Rx(roll), angles in degrees.
inline Eigen::Quaterniond fromEulerDeg(double roll_deg, double pitch_deg, double yaw_deg) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll_deg * kDeg, Eigen::Vector3d::UnitX()));
}

/// The angle between the two attitudes' vertical axes [deg]: the tilt error, blind to yaw.
inline double tiltErrorDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const Eigen::Vector3d za = a * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d zb = b * Eigen::Vector3d::UnitZ();
  return std::atan2(za.cross(zb).norm(), za.dot(zb)) / kDeg;
}

/// The whole rotation between two attitudes [deg].
inline double angleDeg(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.angularDistance(b) / kDeg;
}

/// Heading of the body x axis (ZYX yaw) [deg].
inline double yawDeg(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d r = q.toRotationMatrix();
  return std::atan2(r(1, 0), r(0, 0)) / kDeg;
}

class SyntheticImu {
 public:
  explicit SyntheticImu(std::uint64_t seed = 1, double accel_noise_m_s2 = 0.0,
                        double gyro_noise_rad_s = 0.0)
      : rng_(seed), accel_noise_(accel_noise_m_s2), gyro_noise_(gyro_noise_rad_s) {}

  /// What the IMU reads at `time_ns` for the true attitude, body rate and the IMU's acceleration
  /// in world; gyro_bias is added to the rate.
  ImuSample sample(std::int64_t time_ns, const Eigen::Quaterniond& q_true,
                   const Eigen::Vector3d& rate_rad_s,
                   const Eigen::Vector3d& accel_world_m_s2 = Eigen::Vector3d::Zero()) {
    ImuSample s;
    s.time_ns = time_ns;
    // Specific force: acceleration minus gravity, in body.
    s.accel_m_s2 = q_true.conjugate() * (accel_world_m_s2 - kGravityWorld) + noise(accel_noise_);
    s.gyro_rad_s = rate_rad_s + gyro_bias + noise(gyro_noise_);
    return s;
  }

  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero();

 private:
  Eigen::Vector3d noise(double sigma) {
    if (sigma == 0.0) {
      return Eigen::Vector3d::Zero();
    }
    std::normal_distribution<double> n(0.0, sigma);
    return {n(rng_), n(rng_), n(rng_)};
  }

  std::mt19937_64 rng_;
  double accel_noise_;
  double gyro_noise_;
};

/// ICM-42688-P class noise at 1 kHz: accel 70 ug/sqrt(Hz), gyro 2.8 mdps/sqrt(Hz) over ~500 Hz,
/// rounded up several times over to make the tests harder.
inline constexpr double kAccelNoise_m_s2 = 0.05;
inline constexpr double kGyroNoise_rad_s = 0.005;

}  // namespace qrecover::estimation::test
