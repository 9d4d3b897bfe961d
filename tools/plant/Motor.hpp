#pragma once
// One motor + propeller + sensorless ESC: X-configuration geometry, thrust T = kT w^2, the yaw
// reaction torque, and the speed as a first-order lag toward command * w_max * V / V_nominal with
// separate up and down time constants and a stop/restart behaviour of a sensorless ESC. Pure.
//
// Numbering (PX4 quad X, body FRD, seen from above), l = arm length:
//   motor 1 (index 0) front-right CCW (+l/sqrt2, +l/sqrt2, z_r)
//   motor 2 (index 1) rear-left   CCW (-l/sqrt2, -l/sqrt2, z_r)
//   motor 3 (index 2) front-left  CW  (+l/sqrt2, -l/sqrt2, z_r)
//   motor 4 (index 3) rear-right  CW  (-l/sqrt2, +l/sqrt2, z_r)
// Thrust acts along body -z at the motor. A CCW rotor (seen from above) drags the body clockwise
// seen from above, which is a positive yaw in FRD: yaw torque +c_q T for CCW, -c_q T for CW.
//
// Stop and restart: once a motor whose target is below `stop_speed_rpm` has coasted below it,
// the ESC has lost its back-EMF lock: the motor is stopped (speed 0). A later command whose target
// is at or above the stop speed spins it up only after `restart_delay_s` (the sensorless start-up:
// alignment and open-loop ramp, about 0.1 s on AM32/BLHeli class ESCs). The idle floor of the
// daemon (0.06 of full scale, about 1800 rpm) is far above the stop speed, so it never stops a
// motor. Gyroscopic and spin-up reaction torques of the rotors are not modelled.
#include <Eigen/Core>
#include <algorithm>
#include <array>

namespace qrecover::plant {

inline constexpr double kRpmPerRadS = 60.0 / (2.0 * 3.14159265358979323846);

struct MotorParams {
  double arm_length_m = 0.11;  ///< CG to motor axis, in the body xy plane [m], > 0
  /// Height of the rotor plane in FRD z [m]: negative = above the CG. Default 2 cm above.
  double rotor_plane_z_m = -0.02;
  double max_thrust_n = 16.95;  ///< thrust per motor at max_speed_rpm (paper: 1728 g) [N]
  /// Speed at command 1 and nominal voltage [rev/min]: the full scale the emulated ESC reports in
  /// esc.Status. 5-inch, about 2000 kV on 4S under load.
  double max_speed_rpm = 30'000.0;
  double nominal_voltage_v = 16.0;      ///< battery voltage at which command 1 gives max_speed [V]
  double time_constant_up_s = 0.0125;   ///< speed lag while speeding up (PX4 SITL) [s], > 0
  double time_constant_down_s = 0.025;  ///< speed lag while slowing down (PX4 SITL) [s], > 0
  double yaw_moment_coefficient_m = 0.016;  ///< c_q: yaw torque / thrust (RotorS) [m], >= 0
  double stop_speed_rpm = 300.0;  ///< below this the sensorless ESC loses the motor [rev/min]
  double restart_delay_s = 0.1;   ///< start-up time of a stopped motor [s], >= 0

  [[nodiscard]] double maxSpeedRadS() const { return max_speed_rpm / kRpmPerRadS; }
  /// kT = T_max / w_max^2 [N s^2/rad^2]
  [[nodiscard]] double thrustCoefficient() const {
    return max_thrust_n / (maxSpeedRadS() * maxSpeedRadS());
  }
};

/// Position of motor `index` (0..3) in body FRD [m].
Eigen::Vector3d motorPositionBody(const MotorParams& params, int index);
/// +1 for the CCW motors (1, 2 = index 0, 1), -1 for the CW ones (3, 4 = index 2, 3).
double motorSpinSign(int index);

class Motor {
 public:
  explicit Motor(const MotorParams& params) : params_(params) {}

  /// Command in [0, 1] (DroneCAN RawCommand / 8191); clamped.
  void setCommand(double command_0_1);
  [[nodiscard]] double command() const { return command_; }

  /// Speed the motor heads for at this battery voltage [rad/s].
  [[nodiscard]] double targetSpeedRadS(double battery_voltage_v) const;

  /// Advances the speed by dt_s [s] (exact exponential of the lag within the step).
  void step(double dt_s, double battery_voltage_v);

  /// Sets the speed directly (initial conditions), running, no restart pending.
  void setSpeedRadS(double speed_rad_s);

  [[nodiscard]] double speedRadS() const { return speed_rad_s_; }
  [[nodiscard]] double speedRpm() const { return speed_rad_s_ * kRpmPerRadS; }
  [[nodiscard]] double phaseRad() const { return phase_rad_; }  ///< rotor angle, wrapped [0, 2pi)
  [[nodiscard]] bool stopped() const { return stopped_; }
  [[nodiscard]] double thrustN() const { return thrustAt(speed_rad_s_); }
  [[nodiscard]] double thrustAt(double speed_rad_s) const {
    return thrust_scale_ * params_.thrustCoefficient() * speed_rad_s * speed_rad_s;
  }

  /// A weak motor or a chipped propeller: the thrust at a given speed, and with it the rotor's
  /// yaw torque (c_q T), is this fraction of the nominal kT w^2 (>= 0). The speed, and so the
  /// ESC's reported rpm and the battery load, are those of a healthy rotor: what the daemon sees
  /// of a damaged prop is only the vehicle's motion.
  void setThrustScale(double scale) { thrust_scale_ = std::max(scale, 0.0); }
  [[nodiscard]] double thrustScale() const { return thrust_scale_; }

 private:
  MotorParams params_;
  double command_ = 0.0;
  double speed_rad_s_ = 0.0;
  double phase_rad_ = 0.0;
  bool stopped_ = true;
  double restart_elapsed_s_ = 0.0;  // time a start-up has been pending [s]
  double thrust_scale_ = 1.0;
};

/// The command that makes the four motors' total thrust m g at this battery voltage, in [0, 1]
/// (steady state, all four equal).
double hoverCommand(const MotorParams& params, double mass_kg, double gravity_m_s2,
                    double battery_voltage_v);

}  // namespace qrecover::plant
