#pragma once
// The contact law of the bumpers (paper §3.2): Hunt-Crossley normal force, eq. 9,
//   F_n = k d^n + lambda d^n d_dot,  clipped at >= 0 (a contact pushes, never pulls),
// with lambda from the model's EXACT restitution relation instead of eq. 10. Integrating
// m v dv = -k x^n (1 + (lambda/k) v) dx over compression (v_i -> 0) and restitution (0 -> -e v_i)
// gives, for any n, with u = lambda v_i / k:
//   ln((1 + u) / (1 - e u)) = (1 + e) u,   u in (0, 1/e).
// Eq. 10, u = 6 (1 - e) / ((2e - 1)^2 + 3), is this relation's first-order solution at e -> 1
// (both give u = 1.5 (1 - e)); at e = 0.5 it yields a restitution of about 0.59 instead of 0.5.
// u depends on e only; lambda = u k / v_i is set once per contact episode from its approach speed.
// Tangential: Coulomb friction mu F_n, linear below a slip speed (no stick state). Pure.
//
// Defaults, for 3D-printed nylon (PA12) bumper rings around 5-inch props (no published values;
// reasoning also in tools/emulator/scenarios/README.md):
//  - n = 1: a thin ring hit on its rim flexes like a curved beam, a linear spring; the Hertzian
//    n = 1.5 is for the local compression of solid bodies, which is much stiffer and negligible.
//  - k = 2.4e4 N/m: a single-spring contact of the 0.536 kg vehicle lasts t = pi sqrt(m/k) =
//    15 ms (the 10-20 ms of a flexing guard hit), peaks at v sqrt(k m) = 224 N (43 g) and
//    deflects 9.5 mm at 2 m/s, which a 75 mm nylon ring takes without breaking.
//  - e = 0.5: nylon guards bounce, but the ring's flexing and the frame's vibration dissipate
//    much of the energy (the paper's vehicle "can be bounced away").
//  - mu = 0.3: nylon on painted wall or wood, dry.
#include <optional>

namespace qrecover::plant {

struct ContactParams {
  double stiffness = 2.4e4;      ///< k [N/m^n], > 0
  double exponent = 1.0;         ///< n [1], [1, 2]
  double restitution = 0.5;      ///< e [1], [0.05, 0.95]
  double friction = 0.3;         ///< mu [1], [0, 2]
  double slip_speed_m_s = 0.01;  ///< below this tangential speed friction is linear [m/s], > 0
  double min_impact_speed_m_s = 0.01;  ///< floor of v_i when lambda is set [m/s], > 0
  double ring_radius_m = 0.0755;       ///< bumper ring: 5-inch prop radius 0.0635 m + 12 mm [m]
  /// Height of the bumper rings in FRD z from the frame's reference point [m] (negative = above):
  /// where a wall meets the vehicle. Unset: in the rotor plane (MotorParams::rotor_plane_z_m), as
  /// on the paper's vehicle; set for a guard hung below or above the propellers.
  std::optional<double> ring_z_m;
};

/// u = lambda v_i / k from the exact relation, by bisection on (0, 1/e); 0 for e >= 1.
double huntCrossleyDampingRatio(double restitution);
/// The exact relation's residual ln((1+u)/(1-e u)) - (1+e) u (for tests).
double huntCrossleyResidual(double u, double restitution);
/// Eq. 10's u = 6 (1 - e) / ((2e - 1)^2 + 3) (for comparison only).
double huntCrossleyDampingRatioEq10(double restitution);

/// eq. 9: normal force [N] at penetration d [m] >= 0 and penetration rate d_dot [m/s], with
/// damping lambda [N s/m^(n+1)]; clipped at >= 0.
double huntCrossleyForce(const ContactParams& params, double lambda, double d_m, double d_dot_m_s);

}  // namespace qrecover::plant
