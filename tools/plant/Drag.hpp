#pragma once
// Aerodynamic drag of the body and rotational damping. Small defaults: at 2 m/s the body drag is
// 0.08 N (1.5 % of the weight; a 5-inch quad's frontal area of about 0.01 m^2 at C_d ~ 1 gives
// 0.025 N, plus rotor drag), and a 10 rad/s spin loses under 1 % of its rate per second. Pure.
#include "tools/plant/RigidBody.hpp"

namespace qrecover::plant {

struct DragParams {
  double linear_n_per_m_s = 0.02;          ///< F = -c1 v [N/(m/s)], >= 0
  double quadratic_n_per_m2_s2 = 0.01;     ///< F = -c2 |v| v [N/(m/s)^2], >= 0
  double rotational_n_m_per_rad_s = 2e-5;  ///< tau = -c_w w, body [N m/(rad/s)], >= 0
};

/// Drag force (world, through the CG) and damping torque (body) at `state`.
Wrench dragWrench(const DragParams& params, const RigidBodyState& state);

}  // namespace qrecover::plant
