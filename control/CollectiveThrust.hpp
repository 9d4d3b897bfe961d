#pragma once
// Collective thrust in RECOVERY: thrust along body -z pushes the vehicle toward the
// ground while the thrust axis points down, so the collective is cut toward the idle floor then
// and restored as the thrust axis comes up:
//   F = F_floor + (F_request - F_floor) max(0, cos(tilt))^exponent
// where cos(tilt) = (body z) . (world z) = 1 - 2 (q_x^2 + q_y^2) is 1 level, 0 on the side,
// negative upside down. F_floor is the four motors' idle thrust; the allocation may still raise
// the collective above F where a roll/pitch torque needs the room (it is the least that can turn
// the vehicle). The exponent 1 keeps the vertical component of the requested thrust at
// F_request cos^2(tilt): half of it at 45 deg. Pure.
#include <Eigen/Geometry>

namespace qrecover::control {

struct CollectiveThrustParams {
  /// Exponent of the cosine ramp [-], in [0.5, 4]; larger cuts more at moderate tilt.
  double exponent = 1.0;
};

/// Collective thrust for RECOVERY [N]. request_n: the collective asked for (e.g. hover, m g) [N],
/// >= 0; floor_n: total thrust at the idle floor [N], >= 0; q: attitude q_world_from_body.
/// Never below floor_n.
double recoveryCollective(const CollectiveThrustParams& params, double request_n, double floor_n,
                          const Eigen::Quaterniond& q);

/// cos of the angle between body z and world z, in [-1, 1].
double cosTilt(const Eigen::Quaterniond& q);

}  // namespace qrecover::control
