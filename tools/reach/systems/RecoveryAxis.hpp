#pragma once
// The recovery-axis model (control/RecoveryAxisModel.hpp: the equations and their version) as a
// system of the solver: state (theta, omega), no control (the controller is fixed, the dummy
// control has zero gain), the two disturbances d1, d2 in [-1, 1] maximising (capture roles).
#include <array>

#include "control/RecoveryAxisModel.hpp"
#include "tools/reach/Dynamics.hpp"
#include "tools/reach/Sets.hpp"

namespace qrecover::reach::systems {

using control::RecoveryAxisParams;

template <class Real>
class RecoveryAxis : public ControlAndDisturbanceAffine<RecoveryAxis<Real>, Real, 2, 1, 2,
                                                        Box<Real, 1>, Box<Real, 2>> {
  using Base =
      ControlAndDisturbanceAffine<RecoveryAxis<Real>, Real, 2, 1, 2, Box<Real, 1>, Box<Real, 2>>;

 public:
  explicit RecoveryAxis(const RecoveryAxisParams& params)
      : Base(symmetricBox<Real, 1>({Real(0)}), symmetricBox<Real, 2>({Real(1), Real(1)})),
        model_(params) {}

  /// The controller's commanded angular acceleration a_c at (theta, omega), outside the band.
  [[nodiscard]] Real commandedAcceleration(Real theta, Real omega) const {
    return model_.commandedAcceleration(theta, omega);
  }

  std::array<Real, 2> drift(const std::array<Real, 2>& x) const {
    return {x[1], model_.acceleration(x[0], x[1])};
  }
  std::array<std::array<Real, 1>, 2> controlGain(const std::array<Real, 2>&) const {
    return {{{Real(0)}, {Real(0)}}};
  }
  std::array<std::array<Real, 2>, 2> disturbanceGain(const std::array<Real, 2>& x) const {
    const std::array<Real, 2> gains = model_.disturbanceGains(x[0], x[1]);
    return {{{Real(0), Real(0)}, {gains[0], gains[1]}}};
  }

 private:
  control::RecoveryAxisDynamics<Real> model_;
};

}  // namespace qrecover::reach::systems
