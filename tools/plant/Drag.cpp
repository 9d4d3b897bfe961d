#include "tools/plant/Drag.hpp"

namespace qrecover::plant {

Wrench dragWrench(const DragParams& params, const RigidBodyState& state) {
  const Eigen::Vector3d& v = state.velocity_m_s;
  Wrench w;
  w.force_world_n = -(params.linear_n_per_m_s + params.quadratic_n_per_m2_s2 * v.norm()) * v;
  w.torque_body_n_m = -params.rotational_n_m_per_rad_s * state.rate_rad_s;
  return w;
}

}  // namespace qrecover::plant
