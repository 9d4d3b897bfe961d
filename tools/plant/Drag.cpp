#include "tools/plant/Drag.hpp"

namespace qrecover::plant {

Wrench dragWrench(const DragParams& params, const RigidBodyState& state) {
  const Eigen::Vector3d& v = state.velocity_m_s;
  Wrench w;
  w.force_world_n = -(params.linear_n_per_m_s + params.quadratic_n_per_m2_s2 * v.norm()) * v;
  w.torque_body_n_m = -params.rotational_n_m_per_rad_s * state.rate_rad_s;
  return w;
}

Wrench rotorDragWrench(const DragParams& params, const MotorParams& motor,
                       const RigidBodyState& state, const std::array<double, 4>& speed_rad_s) {
  const Eigen::Vector3d velocity_body = state.q_world_from_body.conjugate() * state.velocity_m_s;
  Eigen::Vector3d force_body = Eigen::Vector3d::Zero();
  Wrench w;
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d hub = motorPositionBody(motor, i);
    Eigen::Vector3d in_plane = velocity_body + state.rate_rad_s.cross(hub);
    in_plane.z() = 0.0;  // the rotor plane is the body xy plane
    const Eigen::Vector3d f =
        -params.rotor_n_per_rad_s_m_s * speed_rad_s[static_cast<std::size_t>(i)] * in_plane;
    force_body += f;
    w.torque_body_n_m += hub.cross(f);
  }
  w.force_world_n = state.q_world_from_body * force_body;
  return w;
}

}  // namespace qrecover::plant
