#pragma once
// Gyro bias and level attitude before arming, with the vehicle at rest: the mean gyro over a
// window is the bias (the Earth's rate, 7e-5 rad/s, is below any MEMS gyro's noise), the mean
// specific force gives roll and pitch. Any sign of motion restarts the window, so a vehicle
// picked up or bumped never seeds a wrong bias. This also gives the bias about the vertical, which
// the attitude estimator cannot observe without a magnetometer.
//
// Pure: running sums, no allocation, time from the samples.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "estimation/ImuSample.hpp"

namespace qrecover::estimation {

struct GyroBiasCalibratorConfig {
  /// Length of the rest window [s], range [0.1, 60].
  double duration_s = 1.0;
  /// A sample whose gyro differs from the window's running mean by more than this on any axis
  /// restarts the window [rad/s], range (0, 1]. 0.05 rad/s = 2.9 deg/s: some 50 sigma of the
  /// ICM-42688-P's noise at 1 kHz, far below a hand-held vehicle's rates.
  double max_gyro_deviation_rad_s = 0.05;
  /// A sample whose specific force norm is further than this from 1 g restarts the window [g],
  /// range (0, 1].
  double max_accel_norm_error_g = 0.05;
  /// A sample whose specific force differs from the window's running mean by more than this (norm)
  /// restarts the window [m/s^2], range (0, 10]: a slow tilt or a push.
  double max_accel_deviation_m_s2 = 0.5;
};

class GyroBiasCalibrator {
 public:
  explicit GyroBiasCalibrator(const GyroBiasCalibratorConfig& config = {}) noexcept;

  /// Adds one sample. A clipped sample, motion (see the config) or time going backwards restarts
  /// the window (counted in restarts()); a sample at the same time as the last is ignored. Once
  /// done(), samples are ignored until reset().
  void addSample(const ImuSample& sample) noexcept;

  /// Starts over: a new window, no result, restarts() zero.
  void reset() noexcept;

  /// The window reached duration_s at rest: bias() and levelAttitude() are valid.
  bool done() const noexcept { return done_; }
  /// The mean gyro over the window [rad/s]: true rate = gyro - bias. Zero until done().
  const Eigen::Vector3d& bias() const noexcept { return bias_rad_s_; }
  /// The mean specific force over the window [m/s^2], body. Zero until done().
  const Eigen::Vector3d& meanSpecificForce() const noexcept { return mean_accel_m_s2_; }
  /// Roll and pitch from the mean gravity direction, yaw 0: the seed of AttitudeEstimator::reset.
  const Eigen::Quaterniond& levelAttitude() const noexcept { return level_; }
  /// Times the window restarted because of motion, clipping or time going backwards.
  std::uint32_t restarts() const noexcept { return restarts_; }
  /// Samples in the current window (in the final window once done()).
  std::uint32_t samples() const noexcept { return count_; }

 private:
  void restart(const ImuSample& sample) noexcept;
  bool moving(const ImuSample& sample) const noexcept;

  GyroBiasCalibratorConfig config_;
  Eigen::Vector3d gyro_sum_rad_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_sum_m_s2_ = Eigen::Vector3d::Zero();
  std::uint32_t count_ = 0;
  std::int64_t start_ns_ = 0;
  std::int64_t last_ns_ = 0;
  std::uint32_t restarts_ = 0;
  bool done_ = false;
  Eigen::Vector3d bias_rad_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d mean_accel_m_s2_ = Eigen::Vector3d::Zero();
  Eigen::Quaterniond level_ = Eigen::Quaterniond::Identity();
};

}  // namespace qrecover::estimation
