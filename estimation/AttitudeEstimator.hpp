#pragma once
// The attitude estimator: a quaternion complementary filter of Mahony type run at the IMU rate,
// with gyro bias estimation, behaving as PX4's attitude_estimator_q does where it matters for a
// collision (docs/REFERENCE.md §2): the accelerometer corrects the tilt only while it reads about 1
// g, the vehicle turns slowly, no axis clipped and no collision is flagged, so across an impact and
// the tumble after it the attitude is pure gyro integration; after a long rejection (without the
// drag model) a boosted gain pulls the tilt back within about 0.5 s.
//
// In flight the accelerometer reads thrust and drag, not gravity: a sustained tilt that accelerates
// the vehicle passes the gate and reads as level. With a drag model (`drag`, on by default for the
// paper's airframe) the tilt correction in flight comes from RotorDragObserver instead: the body
// velocity the rotor drag measures against the one the estimated attitude predicts. On the ground
// (expected thrust below drag_min_thrust_n) and in the boost after a clipped gyro or a gap it is
// Mahony's.
//
// Yaw is unobservable without a magnetometer: the correction is the tilt error only (a rotation
// about a horizontal world axis), so it never turns the heading. Gyro bias about the world
// vertical is likewise unobservable in flight; seed it from GyroBiasCalibrator before arming.
//
// Pure: no I/O, no clock (time comes in the samples), no allocation in update().
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>

#include "estimation/ImuSample.hpp"
#include "estimation/RotorDragObserver.hpp"

namespace qrecover::estimation {

struct AttitudeEstimatorConfig {
  /// Proportional gain of the tilt correction [1/s], range [0, 20]. The tilt error decays as
  /// exp(-kp t): 1 s time constant by default, long enough to average out vibration and short
  /// manoeuvres that pass the gate (PX4's ATT_W_ACC is 0.2).
  double kp = 1.0;
  /// Integral gain of the gyro bias estimate [1/s^2], range [0, 1]. With kp = 1 the slow pole is
  /// at about ki / kp: a bias is learnt within some 10-30 s of flight (PX4's ATT_W_GYRO_BIAS 0.1).
  double ki = 0.1;
  /// Accelerometer gate [g], range (0, 1]: a sample corrects the tilt only when
  /// | |f| - g | < accel_gate_g * g (PX4, Betaflight: 0.9-1.1 g); in flight with the drag model
  /// the gate is RotorDragObserverConfig::innovation_gate_m_s2 instead.
  double accel_gate_g = 0.1;
  /// Rate gate [rad/s], range (0, 35]: the accelerometer corrects the tilt only while the body
  /// turns slower than this. In steady flight the specific force is gravity plus small
  /// accelerations; a tumbling or hard-manoeuvring vehicle reads mostly its thrust, which is
  /// 1 g along body z whatever the attitude when the motors hold 1 g. 1 rad/s = 57 deg/s.
  double accel_max_rate_rad_s = 1.0;
  /// Proportional gain while boosted [1/s], range [0, 50]: 10/s takes a 15 deg tilt error below
  /// 0.5 deg in 0.35 s.
  double boost_kp = 10.0;
  /// How long the boost lasts once the accelerometer is accepted again [s], range [0, 5].
  double boost_duration_s = 0.5;
  /// A rejection of the accelerometer longer than this arms the boost [s], range [0, 10]; so do
  /// a clipped gyro sample and a gap in the samples (the integrated attitude is then suspect).
  /// In flight with the drag model no rejection does, a hit's neither: the gyro carried the
  /// attitude through it, and Mahony's pull there is toward the thrust axis.
  double boost_after_rejection_s = 0.1;
  /// Limit of each axis of the gyro bias estimate [rad/s], range [0, 1]: 0.1 rad/s = 5.7 deg/s,
  /// above any MEMS gyro's zero-rate offset after calibration (ICM-42688-P: +-0.5 deg/s).
  double gyro_bias_limit_rad_s = 0.1;
  /// The bias integrator learns only while the tilt error is below this [rad], range (0, pi/2]:
  /// a transient (initial error, after an impact) is not a bias. 0.05 rad = 2.9 deg, well above
  /// the steady error bias / kp a real bias leaves (0.5 deg/s at kp = 1: 0.5 deg).
  double bias_learn_max_error_rad = 0.05;
  /// Longest step integrated [s], range (0, 1]: a longer gap between two samples is integrated as
  /// max_dt_s (the motion in a gap is unknown; a stale rate over a long gap would do more harm),
  /// counted, and arms the boost. PX4 clamps its dt to 20 ms the same way.
  double max_dt_s = 0.02;
  /// Accepted accelerometer samples averaged for the initial roll and pitch, range [1, 1000].
  std::uint32_t init_samples = 10;
  /// The drag model of the tilt correction in flight (drag_per_s = 0: Mahony's correction always).
  RotorDragObserverConfig drag{};
  /// The drag model holds only in flight: with an expected thrust (setExpectedThrust) below this
  /// [N] the vehicle is taken to be on the ground, at rest. Half the weight of the paper's
  /// airframe (0.536 kg); the daemon sets half the config's.
  double drag_min_thrust_n = 2.63;
};

struct AttitudeEstimate {
  /// Attitude world (NED) from body (FRD), Hamilton, unit norm.
  Eigen::Quaterniond q_world_from_body = Eigen::Quaterniond::Identity();
  /// Body rates, gyro minus the bias estimate [rad/s].
  Eigen::Vector3d rate_rad_s = Eigen::Vector3d::Zero();
  /// Acceleration of the vehicle in world NED, paper eq. 11: R(q) f + g_world [m/s^2]; zero at
  /// rest. Only as good as q: during init it uses the identity attitude.
  Eigen::Vector3d accel_world_m_s2 = Eigen::Vector3d::Zero();
  /// The gyro bias estimate: true rate = gyro - gyro_bias_rad_s [rad/s].
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  bool initialised = false;  ///< roll and pitch have been set (from the accelerometer or reset)
  bool accel_fused = false;  ///< this sample corrected the tilt
  bool drag_aided = false;   ///< ... from the drag model (else from the direction of f)
  /// The drag observer's velocity in world NED [m/s] (zero while it is off or on the ground).
  Eigen::Vector3d velocity_world_m_s = Eigen::Vector3d::Zero();
  bool boosted = false;        ///< this sample was fused with boost_kp
  bool accel_clipped = false;  ///< this sample's accelerometer clipped
  bool gyro_clipped = false;   ///< this sample's gyro clipped
  std::uint64_t samples = 0;   ///< samples given to update()
  std::uint64_t accel_clipped_samples = 0;
  std::uint64_t gyro_clipped_samples = 0;
  /// Samples whose accelerometer failed the gate, clipped or came with a collision flag.
  std::uint64_t accel_rejected_samples = 0;
  /// Samples not integrated: not newer than the last integrated one, or a non-finite gyro.
  std::uint64_t time_faults = 0;
  std::uint64_t time_gaps = 0;  ///< steps longer than max_dt_s, integrated as max_dt_s
  std::int64_t time_ns = 0;     ///< time of the last integrated sample [ns]
};

class AttitudeEstimator {
 public:
  explicit AttitudeEstimator(const AttitudeEstimatorConfig& config = {}) noexcept;

  /// Integrates one sample (gyro over the time since the last sample, with its own dt from the
  /// timestamps) and corrects the tilt from its accelerometer if the gate passes and
  /// `collision_flagged` is false. A sample not newer than the last is not integrated (counted in
  /// time_faults); the outputs are refreshed from it. Until initialised, samples are averaged for
  /// roll and pitch (yaw 0) and nothing is integrated.
  const AttitudeEstimate& update(const ImuSample& sample, bool collision_flagged) noexcept;

  /// Sets the attitude (normalised) and the bias (clamped), e.g. from GyroBiasCalibrator; the
  /// next sample only sets the time reference. Counts are kept.
  void reset(const Eigen::Quaterniond& q_world_from_body,
             const Eigen::Vector3d& gyro_bias_rad_s = Eigen::Vector3d::Zero()) noexcept;

  const AttitudeEstimate& estimate() const noexcept { return estimate_; }
  const AttitudeEstimatorConfig& config() const noexcept { return config_; }

  /// The thrust the motors are commanded to [N], held until the next call: whether the vehicle
  /// flies, for the drag model.
  void setExpectedThrust(double thrust_n) noexcept { expected_thrust_n_ = thrust_n; }

 private:
  void initialiseFrom(const ImuSample& sample, bool accel_usable) noexcept;
  void integrate(const ImuSample& sample, bool accel_usable, double dt_s) noexcept;
  void refreshOutputs(const ImuSample& sample) noexcept;
  /// The tilt error of the drag model, or of the specific force's direction; `acute` false when
  /// the latter is beyond 90 deg.
  Eigen::Vector3d tiltError(const ImuSample& sample, double dt_s, bool& acute) noexcept;
  bool flyingWithDrag() const noexcept {
    return drag_.enabled() && expected_thrust_n_ >= config_.drag_min_thrust_n;
  }

  AttitudeEstimatorConfig config_;
  AttitudeEstimate estimate_;
  Eigen::Vector3d init_accel_sum_m_s2_ = Eigen::Vector3d::Zero();
  std::uint32_t init_count_ = 0;
  bool have_time_ = false;            // time_ns holds a sample's time
  std::int64_t last_fused_ns_ = 0;    // last sample that corrected the tilt (or init/reset)
  std::int64_t boost_until_ns_ = 0;   // boosted while time_ns < this
  bool boost_armed_ = false;          // the next fused sample starts the boost
  double bias_learn_max_sin2_ = 0.0;  // sin^2(bias_learn_max_error_rad)
  RotorDragObserver drag_;
  double expected_thrust_n_ = 0.0;
};

/// Roll and pitch [rad] (yaw 0) of the attitude whose accelerometer reads `specific_force` at
/// rest: f_body = R^T (0, 0, -g). Any nonzero vector; upside down gives roll near pi.
Eigen::Quaterniond levelAttitudeFromSpecificForce(const Eigen::Vector3d& specific_force) noexcept;

}  // namespace qrecover::estimation
