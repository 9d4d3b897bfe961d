#include "tools/plant/RigidBody.hpp"

namespace qrecover::plant {

RigidBodyDerivative rigidBodyDerivative(const MassProperties& mass,
                                        const Eigen::Matrix3d& inertia_inverse,
                                        const RigidBodyState& state, const Wrench& wrench) {
  RigidBodyDerivative d;
  d.velocity_m_s = state.velocity_m_s;
  d.accel_m_s2 = wrench.force_world_n / mass.mass_kg;  // eq. 7
  // eq. 5: q_dot = 1/2 q (x) [0, w]
  const Eigen::Quaterniond& q = state.q_world_from_body;
  const Eigen::Vector3d& w = state.rate_rad_s;
  const Eigen::Vector3d qv = q.vec();
  d.q_dot[0] = -0.5 * qv.dot(w);
  d.q_dot.tail<3>() = 0.5 * (q.w() * w + qv.cross(w));
  // eq. 8: J w_dot = tau - w x J w
  d.angular_accel_rad_s2 =
      inertia_inverse * (wrench.torque_body_n_m - w.cross(mass.inertia_kg_m2 * w));
  return d;
}

RigidBodyState addScaled(const RigidBodyState& state, const RigidBodyDerivative& derivative,
                         double h_s) {
  RigidBodyState next;
  next.position_m = state.position_m + h_s * derivative.velocity_m_s;
  next.velocity_m_s = state.velocity_m_s + h_s * derivative.accel_m_s2;
  const Eigen::Vector4d q =
      Eigen::Vector4d(state.q_world_from_body.w(), state.q_world_from_body.x(),
                      state.q_world_from_body.y(), state.q_world_from_body.z()) +
      h_s * derivative.q_dot;
  next.q_world_from_body = Eigen::Quaterniond(q[0], q[1], q[2], q[3]);
  next.rate_rad_s = state.rate_rad_s + h_s * derivative.angular_accel_rad_s2;
  return next;
}

double rotationalEnergy(const MassProperties& mass, const RigidBodyState& state) {
  return 0.5 * state.rate_rad_s.dot(mass.inertia_kg_m2 * state.rate_rad_s);
}

Eigen::Vector3d angularMomentumWorld(const MassProperties& mass, const RigidBodyState& state) {
  return state.q_world_from_body.toRotationMatrix() * (mass.inertia_kg_m2 * state.rate_rad_s);
}

}  // namespace qrecover::plant
