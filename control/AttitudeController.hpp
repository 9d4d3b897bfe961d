#pragma once
// The attitude controller of the paper (§4.2, eq. 13-16) in PX4's shape (setters and one update
// that returns the body-rate setpoint), tilt first as in Brescianini, Hehn, D'Andrea 2013, with a
// hysteresis on the quaternion sign (Mayhew, Sanfelice, Teel 2011). Pure: no I/O, no clock, no
// allocation.
//
// The law, in body FRD, q = q_world_from_body (Hamilton):
//   q_err = q^-1 (x) q_des                                   eq. 14
// q_err is split into a tilt and a yaw: q_err = q_tilt (x) q_yaw, where q_tilt turns about a
// horizontal body axis (it aligns the thrust axis with the desired one) and q_yaw about body z.
// Then q_err,0 = cos(tilt/2) cos(yaw/2): eq. 16's sign of q_err,0 is the product of two signs,
// one per factor, each choosing between the short and the long way of its own rotation. Each is
// the plain sign (short way) outside its hysteresis band and held inside it (below). The yaw
// angle is scaled by yaw_weight (tilt first), giving the reduced error
//   q_red = q_tilt (x) q_yaw(yaw_weight * yaw)
// and the rate setpoint
//   omega_des = 2 k (.) q_red,1:3                            eq. 15, with k_tau = 2 k
// (for a small error omega_des = k (.) rotation vector, so k is the inverse of the attitude time
// constant, as PX4's MC_ROLL_P). Outside both bands q_red,0 >= 0, so this is eq. 15 with
// sgn(q_red,0) = +1 and omega_des(q) = omega_des(-q) (eq. 13).
//
// Hysteresis: a way is held while its factor is within the band (|cos(tilt/2)| < band, or
// |cos(yaw/2)| < band), i.e. within about 2 asin(band) of a 180 deg tilt or yaw error. "Held" is
// physical, not a quaternion sign: inside the band the controller keeps turning the way it turned
// before: about the body tilt axis it used when it entered the tilt band (near 180 deg of tilt
// the measured axis is noise: every horizontal axis is nearly as short, so the axis is held, not
// only its sign; the vehicle may then pass the antipode, within the band, the long way), and in
// the yaw direction of the previous yaw command. So -q and q still give the same command, and
// estimator noise around a 180 deg error cannot make the command reverse at every sample. Before
// any update (or after resetMemory()) both signs are the short way; an exact tie (exactly 180 deg)
// then takes the tilt axis nearer body +x (then +y) and positive yaw.
//
// Exactly 180 deg of tilt (thrust axes antiparallel, cos(tilt/2) = 0): the yaw of the split is
// undefined; the controller takes yaw = 0, so q_tilt = q_err, a half turn about the horizontal
// body axis (q_err,1, q_err,2, 0) that reaches q_des exactly.
//
// Near 180 deg of tilt the split's yaw is ill-conditioned, so the yaw weight fades linearly to 0
// as cos(tilt/2) goes from 0.2 to 0 (tilt from about 157 to 180 deg): there the vehicle only
// tilts. Any weight in [0, 1] keeps the monotone-error property below.
//
// Rate limit: the roll/pitch part of omega_des is scaled as one vector (it keeps the tilt axis)
// until both |roll rate| and |pitch rate| are within their limits; the yaw rate is clamped alone.
// With equal roll and pitch gains, V = 1 - |q_err,0| then never increases along
// q' = 1/2 q (x) omega_des outside the bands (both parts have a non-negative dot product with
// q_err,1:3).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace qrecover::control {

/// What the last update() saw, for telemetry and tests.
struct AttitudeErrorTerms {
  double tilt_rad = 0.0;   ///< angle between the thrust axis and the desired one [rad], [0, pi]
  double yaw_rad = 0.0;    ///< yaw error of the split after the branch choice [rad], (-2pi, 2pi)
  double q_err_w = 1.0;    ///< |q_err,0| = |cos(tilt/2) cos(yaw/2)|, [0, 1]
  bool tilt_held = false;  ///< the tilt sign came from the memory (inside the band)
  bool yaw_held = false;   ///< the yaw sign came from the memory (inside the band)
  bool tilt_long_way = false;  ///< the tilt turns the long way (held against the plain sign)
  bool yaw_long_way = false;   ///< the yaw turns the long way (held against the plain sign)
};

class AttitudeController {
 public:
  AttitudeController() = default;

  /// Proportional gain k per body axis (roll, pitch, yaw) [1/s], each in (0, 50]; roll and pitch
  /// should be equal (the monotone-error property above needs it). yaw_weight in [0, 1]: the share
  /// of the yaw error corrected together with the tilt (PX4: 0.4).
  void setProportionalGain(const Eigen::Vector3d& gain_1_s, double yaw_weight);

  /// Rate limit per body axis (roll, pitch, yaw) [rad/s], each > 0.
  void setRateLimit(const Eigen::Vector3d& limit_rad_s) { rate_limit_rad_s_ = limit_rad_s; }

  /// Hysteresis band on the sign factors, in [0, 0.5]; 0 = the plain sign of eq. 16 (no
  /// hysteresis). 0.1 holds a sign within about 11.5 deg of a 180 deg error.
  void setSignHysteresis(double band) { band_ = band; }

  /// Desired attitude q_world_from_body (unit quaternion; either sign).
  void setAttitudeSetpoint(const Eigen::Quaterniond& q_des) { q_des_ = q_des.normalized(); }
  [[nodiscard]] const Eigen::Quaterniond& attitudeSetpoint() const { return q_des_; }

  /// Forgets the held signs: the next update takes the short ways.
  void resetMemory();

  /// Body-rate setpoint omega_des [rad/s] for the estimated attitude q (unit, either sign).
  /// Not const: it updates the sign memory.
  Eigen::Vector3d update(const Eigen::Quaterniond& q);

  [[nodiscard]] const AttitudeErrorTerms& lastTerms() const { return terms_; }

 private:
  Eigen::Vector3d gain_1_s_{6.5, 6.5, 2.8};
  double yaw_weight_ = 0.4;
  Eigen::Vector3d rate_limit_rad_s_{3.84, 3.84, 3.49};  // 220, 220, 200 deg/s
  double band_ = 0.1;
  Eigen::Quaterniond q_des_ = Eigen::Quaterniond::Identity();

  // Sign memory: the tilt axis (body x, y) used last outside the tilt band, and the previous yaw
  // direction; valid after an update.
  bool memory_valid_ = false;
  Eigen::Vector2d tilt_axis_memory_ = Eigen::Vector2d::Zero();
  double yaw_direction_memory_ = 1.0;

  AttitudeErrorTerms terms_;
};

/// The level attitude that the shortest tilt reaches from q (same heading): a RECOVERY setpoint.
/// Exactly upside down, the tilt is a half turn about body x.
Eigen::Quaterniond levelAttitudeOf(const Eigen::Quaterniond& q);

}  // namespace qrecover::control
