#pragma once
// The quadrotor as one rigid body (paper §3.1): quaternion kinematics (eq. 5), Newton in the world
// frame (eq. 7) and Euler in the body frame (eq. 8), integrated with classic RK4. Pure: no I/O, no
// allocation.
//
// Frames: world NED (x north, y east, z down), body FRD; q_world_from_body is Hamilton (w x y z).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace qrecover::plant {

struct RigidBodyState {
  Eigen::Vector3d position_m = Eigen::Vector3d::Zero();    ///< CG in world NED [m]
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();  ///< CG velocity in world [m/s]
  Eigen::Quaterniond q_world_from_body = Eigen::Quaterniond::Identity();  ///< unit quaternion
  Eigen::Vector3d rate_rad_s = Eigen::Vector3d::Zero();  ///< angular velocity in body [rad/s]
};

/// The time derivative of a RigidBodyState; q_dot holds dq/dt as a 4-vector (w x y z).
struct RigidBodyDerivative {
  Eigen::Vector3d velocity_m_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_m_s2 = Eigen::Vector3d::Zero();            ///< world acceleration of the CG
  Eigen::Vector4d q_dot = Eigen::Vector4d::Zero();                 ///< dq/dt, (w x y z) [1/s]
  Eigen::Vector3d angular_accel_rad_s2 = Eigen::Vector3d::Zero();  ///< body frame [rad/s^2]
};

struct MassProperties {
  double mass_kg = 0.536;  ///< total mass with battery (paper §5.1) [kg], > 0
  /// Inertia about the CG in body axes [kg m^2], symmetric positive definite. Default: the
  /// reference sheet's estimate m l^2/12 diag(4.5, 4.5, 7), l = 0.11 m.
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Vector3d(2.4e-3, 2.4e-3, 3.8e-3).asDiagonal();
};

/// External force (world, through the CG) and torque (body, about the CG) on the body.
struct Wrench {
  Eigen::Vector3d force_world_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_body_n_m = Eigen::Vector3d::Zero();
};

/// eq. 5, 7, 8. `force_world_n` includes gravity (eq. 7's m g term is the caller's, so that
/// gravity can be switched off in tests). `inertia_inverse` is passed to avoid an inversion per
/// call.
RigidBodyDerivative rigidBodyDerivative(const MassProperties& mass,
                                        const Eigen::Matrix3d& inertia_inverse,
                                        const RigidBodyState& state, const Wrench& wrench);

/// state + h * derivative (the quaternion is not renormalised here).
RigidBodyState addScaled(const RigidBodyState& state, const RigidBodyDerivative& derivative,
                         double h_s);

/// One classic RK4 step of length h_s. `derivative_at(c, state)` returns the derivative at
/// t0 + c h (c in {0, 0.5, 1}) for the given stage state; the quaternion is renormalised after
/// the step (its norm drifts at RK4's truncation error otherwise).
template <typename DerivativeAt>
RigidBodyState rk4Step(const RigidBodyState& state, double h_s, DerivativeAt&& derivative_at) {
  const RigidBodyDerivative k1 = derivative_at(0.0, state);
  const RigidBodyDerivative k2 = derivative_at(0.5, addScaled(state, k1, 0.5 * h_s));
  const RigidBodyDerivative k3 = derivative_at(0.5, addScaled(state, k2, 0.5 * h_s));
  const RigidBodyDerivative k4 = derivative_at(1.0, addScaled(state, k3, h_s));
  RigidBodyDerivative sum;
  sum.velocity_m_s =
      (k1.velocity_m_s + 2.0 * k2.velocity_m_s + 2.0 * k3.velocity_m_s + k4.velocity_m_s) / 6.0;
  sum.accel_m_s2 =
      (k1.accel_m_s2 + 2.0 * k2.accel_m_s2 + 2.0 * k3.accel_m_s2 + k4.accel_m_s2) / 6.0;
  sum.q_dot = (k1.q_dot + 2.0 * k2.q_dot + 2.0 * k3.q_dot + k4.q_dot) / 6.0;
  sum.angular_accel_rad_s2 = (k1.angular_accel_rad_s2 + 2.0 * k2.angular_accel_rad_s2 +
                              2.0 * k3.angular_accel_rad_s2 + k4.angular_accel_rad_s2) /
                             6.0;
  RigidBodyState next = addScaled(state, sum, h_s);
  next.q_world_from_body.normalize();
  return next;
}

/// Rotational kinetic energy 0.5 w^T J w [J].
double rotationalEnergy(const MassProperties& mass, const RigidBodyState& state);
/// Angular momentum about the CG in world axes, R J w [kg m^2/s].
Eigen::Vector3d angularMomentumWorld(const MassProperties& mass, const RigidBodyState& state);

}  // namespace qrecover::plant
