#pragma once
// The plant: rigid body (eq. 5, 7, 8) + four motors + battery + bumper contacts (eq. 9) + drag.
// advance(dt) splits dt into equal RK4 sub-steps of at most max_substep_s. Within a sub-step the
// motor speeds are integrated first (exact exponential lag) and the rigid body sees them
// interpolated linearly between the sub-step's ends; the battery voltage of the sub-step is the
// one at its start, and its charge integrates the current at the start. Contact episodes are
// started and ended between sub-steps. Pure: no I/O, no clock, no allocation in advance().
#include <array>
#include <optional>

#include "tools/plant/Battery.hpp"
#include "tools/plant/Drag.hpp"
#include "tools/plant/Motor.hpp"
#include "tools/plant/PrescribedMotion.hpp"
#include "tools/plant/RigidBody.hpp"
#include "tools/plant/Scene.hpp"

namespace qrecover::plant {

/// Defaults: the paper's airframe (reference sheet §1).
struct QuadrotorParams {
  MassProperties mass;
  MotorParams motor;
  BatteryParams battery;
  ContactParams contact;
  DragParams drag;
  /// Each motor's thrust as a fraction of the nominal (Motor::setThrustScale), motors 1..4: a weak
  /// motor or a chipped propeller. The daemon's config still says nominal.
  std::array<double, 4> motor_thrust_scale{1.0, 1.0, 1.0, 1.0};
  /// Where the CG sits from the frame's reference point (the centre the motors and bumpers are
  /// placed around), body FRD [m]: a battery or payload mounted off-centre. The motors' thrust
  /// and the contacts act at their places seen from this CG; the mass and inertia are unchanged.
  Eigen::Vector3d cg_offset_body_m = Eigen::Vector3d::Zero();
  double gravity_m_s2 = 9.80665;   ///< [m/s^2], world +z
  bool gravity_enabled = true;     ///< false: no gravity (tests)
  bool motors_enabled = true;      ///< false: the motors spin but exert no force or torque (tests)
  bool contact_enabled = true;     ///< false: no contact forces at all
  bool drag_enabled = true;        ///< false: no drag or rotational damping
  double max_substep_s = 0.25e-3;  ///< RK4 sub-step bound [s], (0, 0.01]
};

/// World acceleration of the CG and body angular acceleration at one state.
struct Acceleration {
  Eigen::Vector3d accel_world_m_s2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_accel_body_rad_s2 = Eigen::Vector3d::Zero();
};

/// hoverCommand() of Motor.hpp for this airframe at `battery_voltage_v` [V].
double hoverCommand(const QuadrotorParams& params, double battery_voltage_v);

class Quadrotor {
 public:
  /// The scene's planes are what the vehicle can hit (empty: free space).
  explicit Quadrotor(const QuadrotorParams& params, Scene scene = Scene{});

  void setState(const RigidBodyState& state) {
    state_ = state;
    mean_acceleration_.reset();  // a state set from outside has no motion behind it
  }
  [[nodiscard]] const RigidBodyState& state() const { return state_; }

  /// Commands in [0, 1] for motors 1..4 (index 0..3), held until the next call.
  void setMotorCommands(const std::array<double, 4>& command_0_1);
  /// Motor `index` (0..3) produces `scale` of its nominal thrust from now on (a prop chipped in a
  /// hit; the [[faults.event]] kind "motor_thrust").
  void setMotorThrustScale(int index, double scale);
  /// Sets the motor speeds directly, running (initial conditions, e.g. already at hover).
  void setMotorSpeedsRadS(const std::array<double, 4>& speed_rad_s);

  /// Kinematic mode: the state follows `motion` (non-owning; must outlive its use; nullptr =
  /// free dynamics). The motion's t = 0 is timeS() = 0.
  void setPrescribedMotion(const PrescribedMotion* motion);

  /// Advances the plant by dt_s >= 0 [s].
  void advance(double dt_s);
  [[nodiscard]] double timeS() const { return time_s_; }

  [[nodiscard]] std::array<double, 4> motorSpeedsRadS() const;
  [[nodiscard]] std::array<double, 4> motorSpeedsRpm() const;
  [[nodiscard]] std::array<double, 4> motorPhasesRad() const;
  [[nodiscard]] std::array<double, 4> motorCommands() const;
  [[nodiscard]] const Motor& motor(int index) const {
    return motors_.at(static_cast<std::size_t>(index));
  }

  [[nodiscard]] double batteryVoltageV() const { return battery_.voltageV(); }
  [[nodiscard]] double batteryCurrentA() const { return battery_.currentA(); }
  [[nodiscard]] double batterySoc() const { return battery_.soc(); }

  /// Contacts at the present state (after the last sub-step).
  [[nodiscard]] const ContactReport& contact() const { return contact_; }
  [[nodiscard]] Eigen::Vector3d contactForceWorldN() const { return contact_.wrench.force_world_n; }
  [[nodiscard]] bool contactActive() const { return contact_.active; }
  [[nodiscard]] double penetrationM() const { return contact_.max_penetration_m; }

  /// Accelerations at the present state and motor speeds; in kinematic mode the trajectory's.
  [[nodiscard]] Acceleration acceleration() const;
  /// The mean accelerations over the last advance(): the change of velocity and body rate over
  /// its dt (acceleration() before the first, and in kinematic mode). What the IMU model reads:
  /// a sensor's sample is the band-limited motion between samples, and in a contact the
  /// instantaneous derivative swings with the friction's linear zone, which is stiff against
  /// the sub-step (a hit at the CG's height read 9 g upward while the body's vertical speed
  /// changed by 0.01 m/s).
  [[nodiscard]] Acceleration meanAcceleration() const;

  /// hoverCommand() at the present battery voltage.
  [[nodiscard]] double hoverCommand() const;
  [[nodiscard]] const QuadrotorParams& params() const { return params_; }
  [[nodiscard]] const Scene& scene() const { return contact_model_.scene(); }

 private:
  [[nodiscard]] RigidBodyDerivative derivative(const RigidBodyState& state,
                                               const std::array<double, 4>& speed_rad_s) const;
  void substep(double h_s);
  void noteMeanAcceleration(const RigidBodyState& start, double dt_s);

  QuadrotorParams params_;
  Eigen::Matrix3d inertia_inverse_;
  std::array<Motor, 4> motors_;
  std::array<Eigen::Vector3d, 4> motor_arms_;  // each motor's position from the CG, body [m]
  Battery battery_;
  ContactModel contact_model_;
  RigidBodyState state_;
  ContactReport contact_;
  const PrescribedMotion* motion_ = nullptr;
  Acceleration prescribed_acceleration_;
  std::optional<Acceleration> mean_acceleration_;  // over the last advance(), none before it
  double time_s_ = 0.0;
};

}  // namespace qrecover::plant
