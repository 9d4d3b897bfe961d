#pragma once
// Braking an angle before it reaches a limit: theta' = omega, omega' = u + d, |u| <= a,
// |d| <= b. The avoid problem "keep |theta| < theta_m" has a closed-form finite-horizon answer
// (brakingSafe()), the second validation problem: the same structure as the recovery
// controller's per-axis tilt dynamics with a torque limit.
#include <array>
#include <cmath>

#include "tools/reach/Dynamics.hpp"
#include "tools/reach/Sets.hpp"

namespace qrecover::reach::systems {

template <class Real>
class Braking
    : public ControlAndDisturbanceAffine<Braking<Real>, Real, 2, 1, 1, Box<Real, 1>, Box<Real, 1>> {
  using Base =
      ControlAndDisturbanceAffine<Braking<Real>, Real, 2, 1, 1, Box<Real, 1>, Box<Real, 1>>;

 public:
  /// acceleration_bound a > 0 [rad/s^2], disturbance_bound b >= 0 [rad/s^2].
  Braking(Real acceleration_bound, Real disturbance_bound)
      : Base(symmetricBox<Real, 1>({acceleration_bound}),
             symmetricBox<Real, 1>({disturbance_bound})) {}

  std::array<Real, 2> drift(const std::array<Real, 2>& x) const { return {x[1], Real(0)}; }
  std::array<std::array<Real, 1>, 2> controlGain(const std::array<Real, 2>&) const {
    return {{{Real(0)}, {Real(1)}}};
  }
  std::array<std::array<Real, 1>, 2> disturbanceGain(const std::array<Real, 2>&) const {
    return {{{Real(0)}, {Real(1)}}};
  }
};

/// The largest theta reached within horizon T when braking at full a from (theta, omega),
/// omega >= 0: theta + omega^2/(2a) if the stop comes within T (omega <= a T), else
/// theta + omega T - a T^2/2.
inline double brakingOvershoot(double theta, double omega, double a, double horizon) {
  if (omega <= 0.0) {
    return theta;
  }
  if (omega <= a * horizon) {
    return theta + omega * omega / (2.0 * a);
  }
  return theta + omega * horizon - a * horizon * horizon / 2.0;
}

/// Safe over the horizon: |theta| < theta_m now and the worst-case excursion either way stays
/// below theta_m. Returns the signed margin: > 0 safe, < 0 unsafe [rad].
inline double brakingMargin(double theta, double omega, double a, double theta_m, double horizon) {
  const double up = theta_m - brakingOvershoot(theta, omega, a, horizon);
  const double down = theta_m - brakingOvershoot(-theta, -omega, a, horizon);
  const double now = theta_m - std::abs(theta);
  return std::min(now, std::min(up, down));
}

}  // namespace qrecover::reach::systems
