#pragma once
// A holonomic point x' = v u + d in R^N, |u| <= 1, |d| <= d_max (balls). From a ball target
// of radius r the reachable set grows at speed v - d_max: V = |x| - r - (v - d_max) t, a
// smooth solution away from the origin for measuring the order of convergence.
#include <array>
#include <cstddef>

#include "tools/reach/Dynamics.hpp"
#include "tools/reach/Sets.hpp"

namespace qrecover::reach::systems {

template <class Real, std::size_t N>
class Holonomic : public ControlAndDisturbanceAffine<Holonomic<Real, N>, Real, N, N, N,
                                                     Ball<Real, N>, Ball<Real, N>> {
  using Base =
      ControlAndDisturbanceAffine<Holonomic<Real, N>, Real, N, N, N, Ball<Real, N>, Ball<Real, N>>;

 public:
  /// speed v > 0 [m/s], disturbance_speed d_max >= 0 [m/s].
  Holonomic(Real speed, Real disturbance_speed)
      : Base(Ball<Real, N>{{}, Real(1)}, Ball<Real, N>{{}, disturbance_speed}), speed_(speed) {}

  std::array<Real, N> drift(const std::array<Real, N>&) const { return {}; }
  std::array<std::array<Real, N>, N> controlGain(const std::array<Real, N>&) const {
    std::array<std::array<Real, N>, N> g{};
    for (std::size_t i = 0; i < N; ++i) {
      g[i][i] = speed_;
    }
    return g;
  }
  std::array<std::array<Real, N>, N> disturbanceGain(const std::array<Real, N>&) const {
    std::array<std::array<Real, N>, N> e{};
    for (std::size_t i = 0; i < N; ++i) {
      e[i][i] = Real(1);
    }
    return e;
  }

 private:
  Real speed_;
};

}  // namespace qrecover::reach::systems
