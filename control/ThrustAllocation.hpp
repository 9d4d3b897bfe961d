#pragma once
// Thrust allocation for the PX4 quad X (config/Config.hpp): body torques and collective thrust to
// four motor thrusts, with saturation handled by priority. Pure, no allocation.
//
// Geometry, body FRD, d = arm_length / sqrt(2), c = c_q (yaw torque per thrust):
//   motor 1 front-right CCW (+d, +d)   motor 2 rear-left CCW (-d, -d)
//   motor 3 front-left  CW  (+d, -d)   motor 4 rear-right CW (-d, +d)
// Thrust T_i acts along body -z at (x_i, y_i), so roll tau_x = -sum y_i T_i, pitch
// tau_y = sum x_i T_i, yaw tau_z = c (T_1 + T_2 - T_3 - T_4), collective F = sum T_i. The columns
// of the mixer are orthogonal, so its inverse is
//   T_i = F/4 + sx_i tau_x/(4d) + sy_i tau_y/(4d) + sz_i tau_z/(4c),
//   sx = (-1, +1, +1, -1), sy = (+1, -1, +1, -1), sz = (+1, +1, -1, -1).
//
// Priorities, each T_i within [min_n, max_n] (the idle floor to full thrust):
//  1. roll/pitch: if their differential thrusts spread wider than max_n - min_n, both torques are
//     scaled by one factor (the commanded roll/pitch torque direction is kept);
//  2. collective: shifted (up or down) by the least that fits the roll/pitch differentials. With
//     allow_collective_increase = false (PX4 without airmode, the baseline) it may only come down;
//     where it would have to rise the roll/pitch torque is scaled down instead;
//  3. yaw last: clamped to what is left between the limits, never shifting the collective.
#include <Eigen/Core>
#include <array>

#include "control/MotorModel.hpp"

namespace qrecover::control {

struct MixerGeometry {
  double arm_length_m = 0.11;              ///< centre of mass to motor axis [m], > 0
  double yaw_torque_per_thrust_m = 0.016;  ///< c_q [m], > 0
};

/// Which limits one allocation hit.
struct AllocationStatus {
  bool roll_pitch_saturated = false;  ///< roll/pitch torque scaled by roll_pitch_scale < 1
  bool collective_raised = false;     ///< collective above the request (to make torque room or
                                      ///< to hold the idle floor)
  bool collective_lowered = false;    ///< collective below the request
  bool yaw_saturated = false;         ///< yaw torque clamped
  double roll_pitch_scale = 1.0;      ///< factor on the roll/pitch torque, [0, 1]
  /// roll, pitch, yaw could not be delivered in full (for the rate integral's anti-windup).
  [[nodiscard]] std::array<bool, 3> axisSaturated() const {
    return {roll_pitch_saturated, roll_pitch_saturated, yaw_saturated};
  }
};

struct AllocationResult {
  std::array<double, 4> thrust_n{};                      ///< motors 1..4 [N]
  Eigen::Vector3d torque_n_m = Eigen::Vector3d::Zero();  ///< delivered body torque [N m]
  double collective_n = 0.0;                             ///< delivered collective thrust [N]
  AllocationStatus status;
};

class ThrustAllocator {
 public:
  explicit ThrustAllocator(const MixerGeometry& geometry = MixerGeometry{});

  /// torque_n_m: desired body torque [N m]; collective_n: desired total thrust [N], >= 0;
  /// limits: per-motor thrust range at the present voltage [N] (MotorModel::limits).
  [[nodiscard]] AllocationResult allocate(const Eigen::Vector3d& torque_n_m, double collective_n,
                                          const ThrustLimits& limits,
                                          bool allow_collective_increase) const;

  /// Body torque [N m] of four thrusts [N].
  [[nodiscard]] Eigen::Vector3d torqueOf(const std::array<double, 4>& thrust_n) const;

  /// The motor (0..3) whose thrust alone turns the thrust axis toward `up_body` (the world's up
  /// in body axes) with the largest torque. Per newton of thrust, one motor's arm about the
  /// levelling axis reaches l (d = l / sqrt(2) at the worst heading), more than any pair, whose
  /// thrust presses a pinned vehicle into the wall as much (docs/REACHABILITY.md).
  [[nodiscard]] std::size_t leverMotor(const Eigen::Vector3d& up_body) const;

 private:
  double half_diagonal_m_;  // d = l / sqrt(2)
  double yaw_coefficient_m_;
};

}  // namespace qrecover::control
