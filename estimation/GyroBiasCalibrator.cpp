#include "estimation/GyroBiasCalibrator.hpp"

#include <cmath>

#include "estimation/AttitudeEstimator.hpp"

namespace qrecover::estimation {

GyroBiasCalibrator::GyroBiasCalibrator(const GyroBiasCalibratorConfig& config) noexcept
    : config_(config) {}

void GyroBiasCalibrator::reset() noexcept {
  gyro_sum_rad_s_.setZero();
  accel_sum_m_s2_.setZero();
  count_ = 0;
  restarts_ = 0;
  done_ = false;
  bias_rad_s_.setZero();
  mean_accel_m_s2_.setZero();
  level_ = Eigen::Quaterniond::Identity();
}

bool GyroBiasCalibrator::moving(const ImuSample& sample) const noexcept {
  if (sample.accel_clipped || sample.gyro_clipped || !sample.gyro_rad_s.allFinite() ||
      !sample.accel_m_s2.allFinite()) {
    return true;
  }
  const double norm_error_m_s2 = std::abs(sample.accel_m_s2.norm() - kGravity_m_s2);
  if (norm_error_m_s2 > config_.max_accel_norm_error_g * kGravity_m_s2) {
    return true;
  }
  if (count_ == 0) {
    return false;
  }
  const double n = static_cast<double>(count_);
  const Eigen::Vector3d gyro_deviation = sample.gyro_rad_s - gyro_sum_rad_s_ / n;
  const Eigen::Vector3d accel_deviation = sample.accel_m_s2 - accel_sum_m_s2_ / n;
  return gyro_deviation.cwiseAbs().maxCoeff() > config_.max_gyro_deviation_rad_s ||
         accel_deviation.norm() > config_.max_accel_deviation_m_s2;
}

void GyroBiasCalibrator::restart(const ImuSample& sample) noexcept {
  ++restarts_;
  gyro_sum_rad_s_.setZero();
  accel_sum_m_s2_.setZero();
  count_ = 0;
  last_ns_ = sample.time_ns;
}

void GyroBiasCalibrator::addSample(const ImuSample& sample) noexcept {
  if (done_) {
    return;
  }
  if (count_ > 0 && sample.time_ns == last_ns_) {
    return;
  }
  if ((count_ > 0 && sample.time_ns < last_ns_) || moving(sample)) {
    restart(sample);
    return;
  }
  if (count_ == 0) {
    start_ns_ = sample.time_ns;
  }
  gyro_sum_rad_s_ += sample.gyro_rad_s;
  accel_sum_m_s2_ += sample.accel_m_s2;
  ++count_;
  last_ns_ = sample.time_ns;
  const double window_s = static_cast<double>(sample.time_ns - start_ns_) * 1e-9;
  if (window_s >= config_.duration_s) {
    const double n = static_cast<double>(count_);
    bias_rad_s_ = gyro_sum_rad_s_ / n;
    mean_accel_m_s2_ = accel_sum_m_s2_ / n;
    level_ = levelAttitudeFromSpecificForce(mean_accel_m_s2_);
    done_ = true;
  }
}

}  // namespace qrecover::estimation
