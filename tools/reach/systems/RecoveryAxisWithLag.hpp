#pragma once
// RecoveryAxis with the motor lag as a third state: the angular acceleration the motors deliver,
// y, follows what the controller commands through the motors' first-order lag (docs/
// REACHABILITY.md, "Motor lag"):
//   theta' = omega
//   omega' = y + e0 d1
//   y'     = (a(theta, omega) - y) / tau + (rho |a| d2 + h(theta) d3) / tau,   |d| <= 1
// with a = the commanded acceleration of RecoveryAxis (a_c outside the sign-hysteresis band,
// -k_r omega with the held setpoint's +-h inside it), rho the relative torque error (thrust map,
// inertia, coupling) acting on what is commanded, e0 the command-independent torque bound.
// What the 2-D table approximates by a coast of one time constant. A 3-D solve of this system
// at the table's resolution takes tens of minutes here (coarser grids lose the 3 deg x 15 deg/s
// target), so qrecover-reach does not compute the table from it; tests/reach/LagModelTest flies
// it from every state of the table's set against the table's own worst-case disturbance.
#include <array>
#include <cmath>

#include "tools/reach/Dynamics.hpp"
#include "tools/reach/Sets.hpp"
#include "tools/reach/systems/RecoveryAxis.hpp"

namespace qrecover::reach::systems {

template <class Real>
class RecoveryAxisWithLag : public ControlAndDisturbanceAffine<RecoveryAxisWithLag<Real>, Real, 3,
                                                               1, 3, Box<Real, 1>, Box<Real, 3>> {
  using Base = ControlAndDisturbanceAffine<RecoveryAxisWithLag<Real>, Real, 3, 1, 3, Box<Real, 1>,
                                           Box<Real, 3>>;

 public:
  /// `lag_s`: the motors' time constant tau [s], > 0.
  RecoveryAxisWithLag(const RecoveryAxisParams& params, double lag_s)
      : Base(symmetricBox<Real, 1>({Real(0)}), symmetricBox<Real, 3>({Real(1), Real(1), Real(1)})),
        axis_(params),
        inverse_lag_(static_cast<Real>(1.0 / lag_s)),
        disturbance_(static_cast<Real>(params.disturbance_accel_rad_s2)) {}

  std::array<Real, 3> drift(const std::array<Real, 3>& x) const {
    return {x[1], x[2], (axis_.drift({x[0], x[1]})[1] - x[2]) * inverse_lag_};
  }
  std::array<std::array<Real, 1>, 3> controlGain(const std::array<Real, 3>&) const {
    return {{{Real(0)}, {Real(0)}, {Real(0)}}};
  }
  std::array<std::array<Real, 3>, 3> disturbanceGain(const std::array<Real, 3>& x) const {
    // RecoveryAxis's gains without its own e0, moved behind the lag.
    const auto e = axis_.disturbanceGain({x[0], x[1]});
    const Real relative = e[1][0] - disturbance_;
    return {{{Real(0), Real(0), Real(0)},
             {disturbance_, Real(0), Real(0)},
             {Real(0), relative * inverse_lag_, e[1][1] * inverse_lag_}}};
  }

 private:
  RecoveryAxis<Real> axis_;
  Real inverse_lag_;
  Real disturbance_;
};

}  // namespace qrecover::reach::systems
