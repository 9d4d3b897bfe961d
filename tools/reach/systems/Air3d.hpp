#pragma once
// ToolboxLS's air3D: an evader and a pursuer of the same kind in the evader's frame (Mitchell,
// Bayen, Tomlin 2005). State (x, y, psi) = relative position [m] and heading [rad]; the evader
// turns at a, |a| <= evader turn rate (the control), the pursuer at b, |b| <= pursuer turn rate
// (the disturbance):
//   x'   = -v_e + v_p cos psi + a y
//   y'   =        v_p sin psi - a x
//   psi' = b - a
// Solved as an avoid problem (the evader maximises, the pursuer minimises). The grid's
// dimension 2 must be psi; bind() tabulates cos and sin over it so the row loop has no
// trigonometry.
#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <vector>

#include "tools/reach/Dynamics.hpp"
#include "tools/reach/Sets.hpp"

namespace qrecover::reach::systems {

template <class Real>
class Air3d
    : public ControlAndDisturbanceAffine<Air3d<Real>, Real, 3, 1, 1, Box<Real, 1>, Box<Real, 1>> {
  using Base = ControlAndDisturbanceAffine<Air3d<Real>, Real, 3, 1, 1, Box<Real, 1>, Box<Real, 1>>;

 public:
  /// Speeds [m/s] and turn-rate bounds [rad/s] of evader and pursuer.
  Air3d(Real evader_speed, Real pursuer_speed, Real evader_turn_rate, Real pursuer_turn_rate)
      : Base(symmetricBox<Real, 1>({evader_turn_rate}), symmetricBox<Real, 1>({pursuer_turn_rate})),
        ve_(evader_speed),
        vp_(pursuer_speed) {}

  void bind(const Grid& grid) override {
    if (grid.dims() != 3) {
      throw std::invalid_argument("air3d: needs a 3-D grid (x, y, psi)");
    }
    cos_.resize(grid.nodes(2));
    sin_.resize(grid.nodes(2));
    for (std::size_t k = 0; k < grid.nodes(2); ++k) {
      cos_[k] = static_cast<Real>(std::cos(grid.coordinate(2, k)));
      sin_[k] = static_cast<Real>(std::sin(grid.coordinate(2, k)));
    }
  }

  std::array<Real, 3> drift(const std::array<Real, 3>& x) const {
    return {-ve_ + vp_ * std::cos(x[2]), vp_ * std::sin(x[2]), Real(0)};
  }
  std::array<Real, 3> driftAt(const NodeState<Real, 3>& n) const {
    return {-ve_ + vp_ * cos_[n.index[2]], vp_ * sin_[n.index[2]], Real(0)};
  }
  std::array<std::array<Real, 1>, 3> controlGain(const std::array<Real, 3>& x) const {
    return {{{x[1]}, {-x[0]}, {Real(-1)}}};
  }
  std::array<std::array<Real, 1>, 3> disturbanceGain(const std::array<Real, 3>&) const {
    return {{{Real(0)}, {Real(0)}, {Real(1)}}};
  }

 private:
  Real ve_;
  Real vp_;
  std::vector<Real> cos_;
  std::vector<Real> sin_;
};

}  // namespace qrecover::reach::systems
