#pragma once
// One control step, attitude to RawCommand: AttitudeController (eq. 13-16) ->
// RateController (eq. 17) -> collective cut in RECOVERY (CollectiveThrust) -> ThrustAllocator ->
// MotorModel (voltage compensation) -> four RawCommand values. The mode logic chooses the profile
// (NORMAL or RECOVERY gains and limits) and the setpoint; this class holds only the controllers'
// memories (quaternion sign, rate integral, the last allocation's saturation). Pure: no I/O, no
// clock (dt is passed in), no allocation in step().
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <numbers>

#include "control/AttitudeController.hpp"
#include "control/CollectiveThrust.hpp"
#include "control/MotorModel.hpp"
#include "control/RateController.hpp"
#include "control/ThrustAllocation.hpp"

namespace qrecover::control {

/// The shipped rate integral gain k_i (roll, pitch, yaw) [1/s^2]: PX4's ratio of I to P on the
/// shipped k_r (MC_ROLLRATE_I / MC_ROLLRATE_P = 0.2 / 0.15, MC_YAWRATE_I / MC_YAWRATE_P = 0.1 /
/// 0.2), measured in closed loop in docs/VEHICLE.md.
inline const Eigen::Vector3d kShippedRateIntegralGain_1_s2{27.0, 27.0, 5.0};

/// The airframe as the controller models it (defaults: the paper's, docs/REFERENCE.md §1).
struct ControlAirframe {
  double mass_kg = 0.536;  ///< [kg], > 0
  /// Diagonal of the body inertia [kg m^2], each > 0: m l^2/12 diag(4.5, 4.5, 7), l = 0.11 m.
  Eigen::Vector3d inertia_kg_m2{2.4e-3, 2.4e-3, 3.8e-3};
  double arm_length_m = 0.11;              ///< centre of mass to motor axis [m], > 0
  double max_thrust_per_motor_n = 16.95;   ///< at command 1 and nominal voltage [N], > 0
  double yaw_torque_per_thrust_m = 0.016;  ///< c_q [m], > 0
  double nominal_voltage_v = 16.0;         ///< [V], > 0
  std::int16_t idle_raw = 491;             ///< idle floor, round(0.06 * 8191) [RawCommand]
};

/// Gains and limits of one profile (NORMAL or RECOVERY).
struct ControlProfileParams {
  /// Attitude gain k per axis (roll, pitch, yaw) [1/s], (0, 50]; roll = pitch. PX4's MC_*_P.
  Eigen::Vector3d attitude_gain_1_s{6.5, 6.5, 2.8};
  double yaw_weight = 0.4;  ///< share of the yaw error corrected with the tilt [-], [0, 1]
  /// Body-rate limits (roll, pitch, yaw) [rad/s], > 0. Default 220, 220, 200 deg/s (PX4).
  Eigen::Vector3d rate_limit_rad_s{3.8397, 3.8397, 3.4907};
  Eigen::Vector3d rate_gain_1_s{20.0, 20.0, 10.0};  ///< k_r of eq. 17 [1/s]
  /// k_i of the rate integral [1/s^2], >= 0; 0: eq. 17 as the paper has it. Shipped:
  /// kShippedRateIntegralGain_1_s2.
  Eigen::Vector3d rate_integral_gain_1_s2 = Eigen::Vector3d::Zero();
  /// |tau_i| limit [N m], >= 0: a motor at 75 % and the CG 1 cm off need about 0.08 N m.
  Eigen::Vector3d rate_integral_limit_n_m{0.1, 0.1, 0.02};
  /// false: the profile holds the integral it was handed (neither learns nor forgets it).
  bool rate_integral_learns = true;
  /// The integral learns only while the tilt error is within this [rad], [0, pi]: the trim it
  /// learns is the vehicle's near its setpoint; far from it the errors are the manoeuvre's (a
  /// righting flip), or the vehicle cannot move (held, on the ground) and would only wind it up.
  /// 15 deg: more than a motor at 75 % leaves without the integral (6 deg at 80 %).
  double rate_integral_max_tilt_error_rad = 15.0 * std::numbers::pi / 180.0;
  /// The allocation may raise the collective above the request to make roll/pitch torque room
  /// (false: PX4 without airmode, the baseline).
  bool allow_collective_increase = true;
  /// The collective is cut toward the idle floor while the thrust axis points down.
  bool cut_collective_when_inverted = false;
  CollectiveThrustParams collective;
};

struct AttitudeThrustConfig {
  ControlAirframe airframe;
  ControlProfileParams normal;
  ControlProfileParams recovery;
  double sign_hysteresis = 0.1;  ///< AttitudeController::setSignHysteresis band [-], [0, 0.5]
};

/// qrecover's shipped configuration: NORMAL as PX4 (220 deg/s, yaw weight 0.4), RECOVERY with
/// k = 8/s and 1000 deg/s roll and pitch, yaw weight 0 (levels, damps the yaw rate, leaves the
/// heading to NORMAL), collective raised for torque room, cut while the thrust axis points down.
AttitudeThrustConfig defaultAttitudeThrustConfig();
/// The baseline for comparison: PX4-like limits (220 deg/s roll/pitch, 200 deg/s yaw), no thrust
/// shifting up, no collective cut, the same in both profiles.
AttitudeThrustConfig baselineAttitudeThrustConfig();

enum class ControlProfile : std::uint8_t { kNormal, kRecovery };

struct ControlInput {
  Eigen::Quaterniond q_world_from_body = Eigen::Quaterniond::Identity();  ///< estimate, unit
  Eigen::Vector3d rate_rad_s = Eigen::Vector3d::Zero();            ///< estimated body rates [rad/s]
  Eigen::Quaterniond q_setpoint = Eigen::Quaterniond::Identity();  ///< desired attitude, unit
  double collective_thrust_n = 0.536 * 9.80665;  ///< requested total thrust [N], >= 0
  double battery_voltage_v = 16.0;  ///< measured [V] (out of range: MotorModel fallback)
  double dt_s = 0.001;              ///< since the previous step [s], [0, 0.1]
  ControlProfile profile = ControlProfile::kNormal;
  /// The caller's veto on learning the rate integral this step (the profile's rule and the tilt
  /// gate apply as well): the loop core keeps RECOVERY's first moments, the righting's transient,
  /// out of it.
  bool integral_may_learn = true;
};

struct ControlOutput {
  std::array<std::int16_t, 4> raw_command{};  ///< motors 1..4 [RawCommand], idle_raw..8191
  std::array<double, 4> command_0_1{};        ///< motors 1..4 [-], idle..1
  std::array<double, 4> thrust_n{};           ///< allocated thrust, motors 1..4 [N]
  Eigen::Vector3d rate_setpoint_rad_s = Eigen::Vector3d::Zero();   ///< omega_des [rad/s]
  Eigen::Vector3d torque_setpoint_n_m = Eigen::Vector3d::Zero();   ///< tau_des [N m]
  Eigen::Vector3d torque_allocated_n_m = Eigen::Vector3d::Zero();  ///< delivered [N m]
  double collective_setpoint_n = 0.0;                              ///< after the RECOVERY cut [N]
  double collective_allocated_n = 0.0;                             ///< delivered [N]
  AllocationStatus allocation;
  AttitudeErrorTerms attitude;
  RateControlTerms rate;
  double voltage_used_v = 0.0;  ///< battery voltage the motor model used [V]
};

class AttitudeThrustController {
 public:
  explicit AttitudeThrustController(
      const AttitudeThrustConfig& config = defaultAttitudeThrustConfig());

  /// One control step. Allocates nothing.
  ControlOutput step(const ControlInput& input);

  /// Forgets the sign memory and the last saturation (on a mode entry); keeps the rate integral,
  /// which describes the vehicle (its motors, its centre of gravity), not the manoeuvre.
  void reset();
  /// Zeroes the rate integral as well (disarmed or on the ground: a new flight starts clean).
  void resetIntegral();

  [[nodiscard]] const AttitudeThrustConfig& config() const { return config_; }
  [[nodiscard]] const MotorModel& motorModel() const { return motor_model_; }
  [[nodiscard]] const ThrustAllocator& allocator() const { return allocator_; }
  /// The rate integral tau_i [N m], body.
  [[nodiscard]] const Eigen::Vector3d& rateIntegral() const { return rate_.integral(); }

 private:
  void applyProfile(ControlProfile profile);

  AttitudeThrustConfig config_;
  AttitudeController attitude_;
  RateController rate_;
  ThrustAllocator allocator_;
  MotorModel motor_model_;
  ControlProfile profile_ = ControlProfile::kNormal;
  /// The direction each axis could not deliver at the last step (+1, -1, 0).
  std::array<int, 3> last_saturation_{0, 0, 0};
};

}  // namespace qrecover::control
