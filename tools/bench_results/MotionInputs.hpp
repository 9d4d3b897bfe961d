#pragma once
// The inputs the control-step benchmarks feed the pure steps (qrecover-control-bench,
// qrecover-gbench): a body turning at rates of the given amplitudes, its attitude integrated at
// 1 kHz, and IMU samples with noisy horizontal specific force. Made before any clock starts.
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "estimation/ImuSample.hpp"

namespace qrecover::bench {

struct MotionInput {
  estimation::ImuSample sample;
  Eigen::Quaterniond q;
  Eigen::Vector3d rate;
};

/// rate(t) = (a_x sin 3t, a_y cos 2t, a_z) [rad/s] for `count` milliseconds.
inline std::vector<MotionInput> makeMotionInputs(std::size_t count, std::uint64_t seed,
                                                 const Eigen::Vector3d& rate_amplitude_rad_s) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<MotionInput> table(count);
  Eigen::Quaterniond q = Eigen::Quaterniond::Identity();
  const Eigen::Vector3d& a = rate_amplitude_rad_s;
  for (std::size_t i = 0; i < count; ++i) {
    const double t = static_cast<double>(i) * 1e-3;
    const Eigen::Vector3d rate(a.x() * std::sin(3.0 * t), a.y() * std::cos(2.0 * t), a.z());
    q = (q * Eigen::Quaterniond(Eigen::AngleAxisd(rate.norm() * 1e-3, rate.normalized())))
            .normalized();
    table[i].q = q;
    table[i].rate = rate;
    table[i].sample.accel_m_s2 =
        Eigen::Vector3d(noise(rng), noise(rng), -estimation::kGravity_m_s2);
    table[i].sample.gyro_rad_s = rate;
  }
  return table;
}

/// The tumble after a hard hit: up to 8 rad/s.
inline const Eigen::Vector3d kTumbleRates{8.0, 4.0, 0.5};
/// Steady flight: below the estimator's 1 rad/s accelerometer gate.
inline const Eigen::Vector3d kSteadyRates{0.5, 0.4, 0.2};

}  // namespace qrecover::bench
