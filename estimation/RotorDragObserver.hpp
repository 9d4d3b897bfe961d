#pragma once
// The tilt a multicopter's accelerometer cannot see, recovered from rotor drag (Martin and
// Salaun 2010, "The true role of accelerometer feedback in quadrotor control", ICRA; Leishman,
// Macdonald, Beard and McLain 2014, "Quadrotors and accelerometers: state estimation with an
// improved dynamic model", IEEE CSM 34(1)). In flight the accelerometer reads the thrust along
// body z and the drag in the rotor plane, never gravity: a steady tilt that accelerates the
// vehicle reads "level" to a filter that takes the specific force for -g. The drag makes the body
// velocity observable instead, f_xy = -d(v) v_body,xy with d = mu + c |v| (PX4 EKF2's EKF2_MCOEF
// and EKF2_BCOEF; the rotors' mu grows with their speed, i.e. with the square root of the thrust
// per unit mass, which the accelerometer's z reads: mu = mu_hover sqrt(|f_z| / g)), and a velocity
// driven by the estimated attitude, v' = R (f_model) + g, drifts from the one the drag measures
// exactly as the attitude is wrong. This observer keeps that velocity (world NED) and returns the
// innovation as a tilt error of the same form as Mahony's, so the attitude estimator corrects the
// tilt with it instead of with the direction of f.
//
// The error dynamics, per horizontal axis, linearised at hover (e_v the velocity error, e_g the
// error of the estimated gravity in body, r = mu e_v the innovation):
//   e_v' = e_g - mu (1 + L) e_v,   e_g' = -k r   =>   s^2 + mu (1 + L) s + k mu = 0,
// so L and k are chosen from a bandwidth w_n and a damping zeta: mu (1 + L) = 2 zeta w_n and
// k mu = w_n^2. A drag coefficient wrong by a factor (1 + eps) leaves a tilt error of about
// eps a / g under a sustained acceleration a (0.3 g, eps = 0.3: 5 deg), and none at constant
// speed. docs/VEHICLE.md, "Attitude under sustained thrust".
//
// Pure: no I/O, no clock, no allocation.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace qrecover::estimation {

/// Standard gravity [m/s^2]; gravity in world NED is (0, 0, +kGravity_m_s2).
inline constexpr double kGravity_m_s2 = 9.80665;

struct RotorDragObserverConfig {
  /// mu: the linear drag per unit mass at hover, rotors' and body's [1/s], range [0, 2]; 0 turns
  /// the observer off (the attitude estimator is then the plain Mahony filter). Scaled by
  /// sqrt(|f_z| / g) in flight (the rotors' part, most of it, turns with the rotor speed).
  double drag_per_s = 0.0;
  /// c: the quadratic (body) drag per unit mass, d = mu + c |v| [1/m], range [0, 1].
  double quadratic_drag_per_m = 0.0;
  /// w_n of the tilt loop [rad/s], range (0, 5]: the tilt error decays as exp(-zeta w_n t).
  double bandwidth_rad_s = 0.5;
  /// zeta of the tilt loop, range (0, 2].
  double damping = 0.7;
  /// The world vertical velocity, which no measurement corrects, decays toward 0 with this time
  /// constant [s], range (0, 100]: it enters the body's in-plane velocity only through the tilt.
  double vertical_decay_s = 5.0;
  /// Time constant of the low-pass on |f_z| that scales mu [s], > 0: vibration averaged out.
  double thrust_filter_s = 0.05;
  /// A sample whose rotor-plane reading the model misses by more than this is not fused (the
  /// velocity runs on it as measured) [m/s^2]: 1 g, the collision detector's threshold, so a
  /// contact is rejected in its first samples, before the detector's flag, and vibration (up to
  /// some 2 m/s^2 per rotor on a 5-inch) never is.
  double innovation_gate_m_s2 = kGravity_m_s2;
  /// Limit of each axis of the velocity estimate [m/s].
  double max_speed_m_s = 40.0;
  /// Beyond this tilt the drag loop does not correct [rad], range (0, pi/2): the innovation's
  /// vertical part is rebuilt from the horizontal one, divided by cos(tilt).
  double max_tilt_rad = 1.0;
};

class RotorDragObserver {
 public:
  explicit RotorDragObserver(const RotorDragObserverConfig& config = {}) noexcept;

  [[nodiscard]] bool enabled() const noexcept { return config_.drag_per_s > 0.0; }

  /// The velocity integrated with the measured specific force f [m/s^2, body] over dt_s: what
  /// the accelerometer says while its drag reading is unusable (a hit, a tumble, a gate).
  void propagate(const Eigen::Quaterniond& q_world_from_body, const Eigen::Vector3d& f_body,
                 double dt_s) noexcept;

  /// One step with the drag model: the innovation f_xy - model_xy corrects the velocity, and is
  /// returned as a tilt error (body, normal to the estimated vertical: yaw untouched), Mahony's
  /// measured x estimated in form. Zero (and `tilt_valid()` false) beyond max_tilt_rad.
  Eigen::Vector3d fuse(const Eigen::Quaterniond& q_world_from_body, const Eigen::Vector3d& f_body,
                       double dt_s) noexcept;

  /// What the drag model does not explain of f's rotor-plane part [m/s^2]: near zero in flight
  /// whatever the thrust does, large in a contact.
  [[nodiscard]] Eigen::Vector2d innovation(const Eigen::Quaterniond& q_world_from_body,
                                           const Eigen::Vector3d& f_body) const noexcept;

  /// At rest on the ground: the velocity is zero.
  void reset() noexcept {
    velocity_world_m_s_.setZero();
    thrust_per_kg_ = kGravity_m_s2;
  }

  /// k: the tilt error's proportional gain [1/s].
  [[nodiscard]] double tiltGain() const noexcept { return tilt_gain_per_s_; }
  [[nodiscard]] bool tiltValid() const noexcept { return tilt_valid_; }
  [[nodiscard]] const Eigen::Vector3d& velocityWorld() const noexcept {
    return velocity_world_m_s_;
  }
  [[nodiscard]] const RotorDragObserverConfig& config() const noexcept { return config_; }

 private:
  void integrate(const Eigen::Quaterniond& q_world_from_body, const Eigen::Vector3d& f_body,
                 double dt_s) noexcept;
  [[nodiscard]] Eigen::Vector2d modelInPlane(
      const Eigen::Quaterniond& q_world_from_body) const noexcept;

  RotorDragObserverConfig config_;
  double velocity_gain_ = 0.0;    // L
  double tilt_gain_per_s_ = 0.0;  // k
  double cos_max_tilt_ = 0.0;
  double thrust_per_kg_ = kGravity_m_s2;  // |f_z| low-passed [m/s^2]
  bool tilt_valid_ = false;
  Eigen::Vector3d velocity_world_m_s_ = Eigen::Vector3d::Zero();
};

}  // namespace qrecover::estimation
