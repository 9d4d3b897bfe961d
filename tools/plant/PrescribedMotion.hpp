#pragma once
// Trajectories the vehicle follows without a controller, so that the IMU path can be tested before
// the controller exists. Kinematic: the Quadrotor's state is SET from the trajectory at each step
// (Quadrotor::setPrescribedMotion), the motors keep running (at the commanded, e.g. hover, speed)
// for the vibration model, and acceleration() returns the trajectory's analytic accelerations.
// The scripted wall hit is not here: it is the free mode (no prescribed motion), where the motors
// hold an open-loop command and the contact law decides what happens. Pure.
#include <Eigen/Core>

#include "tools/plant/RigidBody.hpp"

namespace qrecover::plant {

/// The state and its accelerations at one time.
struct KinematicSample {
  RigidBodyState state;
  Eigen::Vector3d accel_world_m_s2 = Eigen::Vector3d::Zero();           ///< of the CG [m/s^2]
  Eigen::Vector3d angular_accel_body_rad_s2 = Eigen::Vector3d::Zero();  ///< [rad/s^2]
};

class PrescribedMotion {
 public:
  virtual ~PrescribedMotion() = default;
  /// The trajectory at t_s [s] since the start of the run.
  [[nodiscard]] virtual KinematicSample at(double t_s) const = 0;
};

/// Attitude from ZYX Euler angles (yaw about z, then pitch about y, then roll about x) [rad].
Eigen::Quaterniond quaternionFromEuler(double roll_rad, double pitch_rad, double yaw_rad);

/// Constant position and attitude (optionally tilted).
class HoverMotion final : public PrescribedMotion {
 public:
  HoverMotion(const Eigen::Vector3d& position_m, double roll_rad, double pitch_rad, double yaw_rad);
  [[nodiscard]] KinematicSample at(double t_s) const override;

 private:
  KinematicSample sample_;
};

struct TiltSweepParams {
  Eigen::Vector3d position_m{0.0, 0.0, -2.0};  ///< fixed CG position, world [m]
  double roll_amplitude_rad = 0.5;             ///< roll = A_r sin(2 pi f_r t) [rad]
  double roll_frequency_hz = 0.5;              ///< [Hz]
  double pitch_amplitude_rad = 0.3;            ///< pitch = A_p sin(2 pi f_p t) [rad]
  double pitch_frequency_hz = 0.3;             ///< [Hz]
  double yaw_rad = 0.0;                        ///< fixed yaw [rad]
};

/// Roll and pitch sinusoids about a fixed point, with analytic q, w and w_dot: with constant
/// yaw, w = (phi_dot, theta_dot cos phi, -theta_dot sin phi) (ZYX Euler rates to body rates).
class TiltSweepMotion final : public PrescribedMotion {
 public:
  explicit TiltSweepMotion(const TiltSweepParams& params) : params_(params) {}
  [[nodiscard]] KinematicSample at(double t_s) const override;
  /// roll and pitch at t_s [rad] (for tests).
  [[nodiscard]] Eigen::Vector2d rollPitchAt(double t_s) const;

 private:
  TiltSweepParams params_;
};

}  // namespace qrecover::plant
