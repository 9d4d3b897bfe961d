#pragma once
// The double integrator x1' = x2, x2' = u + d, |u| <= a, |d| <= b (a matched disturbance).
// Its time to reach the origin is known in closed form (docs/REFERENCE.md §5, timeToReachOrigin()),
// which makes it the solver's first validation problem, and ToolboxLS's doubleIntegratorTTR
// example is one of the benchmarks.
#include <array>
#include <cmath>

#include "tools/reach/Dynamics.hpp"
#include "tools/reach/Sets.hpp"

namespace qrecover::reach::systems {

template <class Real>
class DoubleIntegrator : public ControlAndDisturbanceAffine<DoubleIntegrator<Real>, Real, 2, 1, 1,
                                                            Box<Real, 1>, Box<Real, 1>> {
  using Base = ControlAndDisturbanceAffine<DoubleIntegrator<Real>, Real, 2, 1, 1, Box<Real, 1>,
                                           Box<Real, 1>>;

 public:
  /// control_bound a > 0 [x2-unit/s], disturbance_bound b >= 0 [x2-unit/s].
  DoubleIntegrator(Real control_bound, Real disturbance_bound)
      : Base(symmetricBox<Real, 1>({control_bound}), symmetricBox<Real, 1>({disturbance_bound})) {}

  std::array<Real, 2> drift(const std::array<Real, 2>& x) const { return {x[1], Real(0)}; }
  std::array<std::array<Real, 1>, 2> controlGain(const std::array<Real, 2>&) const {
    return {{{Real(0)}, {Real(1)}}};
  }
  std::array<std::array<Real, 1>, 2> disturbanceGain(const std::array<Real, 2>&) const {
    return {{{Real(0)}, {Real(1)}}};
  }
};

/// Minimum time to bring (x1, x2) to the origin with |u| <= a (bang-bang, one switch):
/// right of the switching curve x1 = -x2|x2|/(2a): (x2 + sqrt(4 a x1 + 2 x2^2))/a, left of it
/// (-x2 + sqrt(-4 a x1 + 2 x2^2))/a [s]. With a matched disturbance |d| <= b use a - b.
inline double timeToReachOrigin(double x1, double x2, double a) {
  const double switching = -x2 * std::abs(x2) / (2.0 * a);
  if (x1 > switching || (x1 == switching && x2 < 0.0)) {
    return (x2 + std::sqrt(4.0 * a * x1 + 2.0 * x2 * x2)) / a;
  }
  return (-x2 + std::sqrt(-4.0 * a * x1 + 2.0 * x2 * x2)) / a;
}

}  // namespace qrecover::reach::systems
