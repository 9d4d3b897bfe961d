#pragma once
// Aerodynamic drag: the body's drag, rotational damping and the rotors' drag. Pure.
//
// Body drag (world frame, through the CG). Small defaults: at 2 m/s it is 0.08 N (1.5 % of the
// weight; a 5-inch quad's frontal area of about 0.01 m^2 at C_d ~ 1 gives 0.025 N), and a
// 10 rad/s spin loses under 1 % of its rate per second.
//
// Rotor drag (blade flapping and induced drag, "momentum drag"): a rotor spinning at w_i that
// moves through the air with the velocity v_i in its own plane feels a force against it that is
// proportional to both, F_i = -k_r w_i v_i,perp (Mahony, Kumar and Corke 2012, "Multirotor aerial
// vehicles", IEEE RAM 19(3), eq. 12; RotorS' rotorDragCoefficient; Leishman et al. 2014). It
// acts at the rotor, in the rotor plane (body xy), so an accelerometer reads it: in steady flight
// the body-frame horizontal specific force is -mu v_body with mu = k_r sum(w_i) / m, the relation
// PX4's EKF2 fuses as EKF2_MCOEF (default 0.15 1/s). docs/VEHICLE.md, "Rotor drag".
#include <array>

#include "tools/plant/Motor.hpp"
#include "tools/plant/RigidBody.hpp"

namespace qrecover::plant {

struct DragParams {
  double linear_n_per_m_s = 0.02;          ///< F = -c1 v [N/(m/s)], >= 0
  double quadratic_n_per_m2_s2 = 0.01;     ///< F = -c2 |v| v [N/(m/s)^2], >= 0
  double rotational_n_m_per_rad_s = 2e-5;  ///< tau = -c_w w, body [N m/(rad/s)], >= 0
  /// k_r of F_i = -k_r w_i v_i,perp per rotor [N/((rad/s)(m/s))], >= 0. 3.0e-5 gives the paper's
  /// airframe mu = 4 k_r w_hover / m = 0.20 1/s at hover (w_hover = 875 rad/s, 0.536 kg), the
  /// middle of the 0.1-0.3 1/s that 5-inch quads show and above PX4's 0.15 default for larger
  /// airframes (a smaller rotor turns faster for its thrust).
  double rotor_n_per_rad_s_m_s = 3.0e-5;
};

/// Body drag force (world, through the CG) and damping torque (body) at `state`.
Wrench dragWrench(const DragParams& params, const RigidBodyState& state);

/// The four rotors' drag at `state` and rotor speeds [rad/s]: the force (world) and its torque
/// about the CG (body), each rotor's applied at its hub with the in-plane air velocity there
/// (v_body + w x r_i, still air).
Wrench rotorDragWrench(const DragParams& params, const MotorParams& motor,
                       const RigidBodyState& state, const std::array<double, 4>& speed_rad_s);

}  // namespace qrecover::plant
