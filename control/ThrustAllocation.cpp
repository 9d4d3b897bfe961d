#include "control/ThrustAllocation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace qrecover::control {
namespace {

constexpr std::array<double, 4> kRollSign{-1.0, +1.0, +1.0, -1.0};
constexpr std::array<double, 4> kPitchSign{+1.0, -1.0, +1.0, -1.0};
constexpr std::array<double, 4> kYawSign{+1.0, +1.0, -1.0, -1.0};
// Relative slack for the flags (round-off is not a saturation).
constexpr double kFlagEps = 1e-9;

}  // namespace

ThrustAllocator::ThrustAllocator(const MixerGeometry& geometry)
    : half_diagonal_m_(geometry.arm_length_m / std::sqrt(2.0)),
      yaw_coefficient_m_(geometry.yaw_torque_per_thrust_m) {}

Eigen::Vector3d ThrustAllocator::torqueOf(const std::array<double, 4>& thrust_n) const {
  Eigen::Vector3d torque = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < 4; ++i) {
    torque.x() += kRollSign.at(i) * half_diagonal_m_ * thrust_n.at(i);
    torque.y() += kPitchSign.at(i) * half_diagonal_m_ * thrust_n.at(i);
    torque.z() += kYawSign.at(i) * yaw_coefficient_m_ * thrust_n.at(i);
  }
  return torque;
}

std::size_t ThrustAllocator::leverMotor(const Eigen::Vector3d& up_body) const {
  // The rotation taking the thrust axis (body -z) toward up is about this body axis.
  const Eigen::Vector3d thrust_axis(0.0, 0.0, -1.0);
  const Eigen::Vector3d levelling_axis = thrust_axis.cross(up_body);
  std::size_t best = 0;
  double best_torque = -1e300;
  for (std::size_t i = 0; i < 4; ++i) {
    std::array<double, 4> alone{};
    alone.at(i) = 1.0;
    const double torque = torqueOf(alone).head<2>().dot(levelling_axis.head<2>());
    if (torque > best_torque) {
      best_torque = torque;
      best = i;
    }
  }
  return best;
}

AllocationResult ThrustAllocator::allocate(const Eigen::Vector3d& torque_n_m, double collective_n,
                                           const ThrustLimits& limits,
                                           bool allow_collective_increase) const {
  AllocationResult result;
  AllocationStatus& status = result.status;
  const double t_min = limits.min_n;
  const double t_max = std::max(limits.max_n, limits.min_n);
  const double range = t_max - t_min;
  const double eps = kFlagEps * std::max(1.0, t_max);

  // 1. Roll/pitch differentials, scaled as one vector if they cannot fit at all.
  std::array<double, 4> rp{};
  for (std::size_t i = 0; i < 4; ++i) {
    rp.at(i) = (kRollSign.at(i) * torque_n_m.x() + kPitchSign.at(i) * torque_n_m.y()) /
               (4.0 * half_diagonal_m_);
  }
  const double rp_min = *std::min_element(rp.begin(), rp.end());
  const double rp_max = *std::max_element(rp.begin(), rp.end());
  double scale = 1.0;
  if (rp_max - rp_min > range) {
    scale = range / (rp_max - rp_min);
  }

  // 2. Collective per motor, shifted by the least that fits.
  const double f_request = std::max(collective_n, 0.0) / 4.0;
  const double f_lo = t_min - scale * rp_min;
  const double f_hi = t_max - scale * rp_max;
  double f = std::clamp(f_request, f_lo, f_hi);
  if (!allow_collective_increase) {
    // May come down, or up to the idle floor, never up to make torque room: scale instead.
    const double f_cap = std::min(std::max(f_request, t_min), f_hi);
    if (f > f_cap) {
      f = f_cap;
      if (rp_min < 0.0) {
        scale = std::min(scale, std::max(f - t_min, 0.0) / (-rp_min));
      }
    }
  }
  for (double& r : rp) {
    r *= scale;
  }
  status.roll_pitch_scale = scale;
  status.roll_pitch_saturated = scale < 1.0 - kFlagEps;
  status.collective_raised = f > f_request + eps;
  status.collective_lowered = f < f_request - eps;

  // 3. Yaw: clamped to the room left by every motor, collective unchanged.
  const double yaw_request = torque_n_m.z() / (4.0 * yaw_coefficient_m_);
  double y_lo = 0.0;
  double y_hi = 0.0;
  bool first = true;
  for (std::size_t i = 0; i < 4; ++i) {
    const double t = f + rp.at(i);
    // T_i + s Y within [t_min, t_max].
    const double lo = kYawSign.at(i) > 0.0 ? t_min - t : t - t_max;
    const double hi = kYawSign.at(i) > 0.0 ? t_max - t : t - t_min;
    y_lo = first ? lo : std::max(y_lo, lo);
    y_hi = first ? hi : std::min(y_hi, hi);
    first = false;
  }
  y_lo = std::min(y_lo, 0.0);
  y_hi = std::max(y_hi, 0.0);
  const double yaw = std::clamp(yaw_request, y_lo, y_hi);
  status.yaw_saturated = std::abs(yaw - yaw_request) > eps;

  double total = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    result.thrust_n.at(i) = std::clamp(f + rp.at(i) + kYawSign.at(i) * yaw, t_min, t_max);
    total += result.thrust_n.at(i);
  }
  result.collective_n = total;
  result.torque_n_m = torqueOf(result.thrust_n);
  return result;
}

}  // namespace qrecover::control
