#pragma once
// The collision detector and the collision-strength estimate (paper §4.1, eq. 11-12).
//
// The paper flags a collision when the world-frame horizontal acceleration a = q (x) f + g exceeds
// 1 g (eq. 11-12). A quadrotor's own thrust is a large specific force too: tilted 45 deg at 2 g of
// thrust it reads more than 1 g horizontally in the world, so a hard manoeuvre (or the recovery
// itself) would trip the bare eq. 12. This detector applies eq. 12 to the RESIDUAL instead, the
// part of the specific force that the vehicle's own thrust does not explain:
//
//   f_cg   = f_imu - alpha x r - w x (w x r)        lever arm from the IMU to the centre of mass
//   r_body = f_cg - (0, 0, -T / m)                  thrust acts along body -z (FRD)
//   r      = R(q) r_body                            world NED
//   r_f    = LP(r)                                  two first-order low-pass stages (vibration)
//   collision  <=>  || [r_f,x, r_f,y] || > threshold (1 g)   or   the accelerometer clipped
//
// With gravity and thrust removed, r is the specific force of the external forces other than
// gravity: contact and (small) drag. Turning, rolling or changing the thrust leaves it near zero.
//
// Angular acceleration alpha is the three-point backward difference of the rate given in (no
// lag for a smoothly varying rate); its noise (gain 2.5 over the rate's, 2.8 rad/s^2 rms at the
// ICM-42688-P's gyro noise and 1 kHz) is removed by the same low-pass that filters the residual,
// the lever-arm terms being linear in it. After the first sample, a gap or a reset it is the
// two-point difference, and zero on the very first sample.
//
// An event: the first sample above the threshold is the onset (`detected` is true on that sample
// only); the event stays active until the residual has stayed at or below the threshold for
// `hold_s`, so the ringing and bounce of one impact are one event; the next sample above the
// threshold after that is a new event (a second impact during recovery). While the residual is
// above the lower `integration_threshold_m_s2` the detector integrates it into the velocity
// change delta_v = integral r dt (world horizontal), the impulse of the contact per unit mass;
// the peak and delta_v decide `strong` (the vehicle goes through IDLING).
//
// Clipping: an accelerometer axis at its end of range (+-16 g on the ICM-42688-P) reads less than
// the truth; a rotor or a manoeuvre never produces 16 g, so a clipped sample counts as above the
// threshold whatever its residual, and delta_v and the peak are then lower bounds.
//
// Pure: no I/O, no clock (time comes in the samples), no allocation in update().
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <limits>

#include "estimation/AttitudeEstimator.hpp"
#include "estimation/ImuSample.hpp"

namespace qrecover::estimation {

struct CollisionDetectorConfig {
  /// Detection threshold on the horizontal world residual [m/s^2], range (0, 160]: the paper's
  /// eq. 12 uses 1 g, which it calls a very slight collision.
  double threshold_m_s2 = 1.0 * kGravity_m_s2;
  /// delta_v integrates the residual while its horizontal norm exceeds this [m/s^2], range
  /// [0, threshold_m_s2]: it takes in the rise and fall of the pulse around the threshold and
  /// leaves out the noise floor of vibration, noise and drag (0.13 g at hover, 0.19-0.26 g in
  /// full-rate rolls and full-throttle steps, after the filter).
  double integration_threshold_m_s2 = 0.3 * kGravity_m_s2;
  /// Hold time [s], range [0, 1]: an event ends (and the detector re-arms) once the residual has
  /// stayed at or below the threshold this long. A bumper contact lasts 10-20 ms and one impact
  /// may touch twice within a few ms (two rings, a bounce); 50 ms joins those into one event and
  /// still detects a second impact 50 ms later.
  double hold_s = 0.05;
  /// Corner frequency of each of the two first-order low-pass stages [Hz], range [10, 2000] and
  /// below half the sample rate. Rotor-synchronous vibration is radial in the rotor plane, i.e.
  /// horizontal in a level vehicle: about 140 Hz and 1.6 m/s^2 at hover, 440-525 Hz (aliased to
  /// 475-560 Hz at 1 kHz ODR) and some 20 m/s^2 at full throttle. The stages are bilinear
  /// (Tustin) discretisations, whose zero at the Nyquist frequency takes the full-throttle
  /// vibration down by 100x or more at 1 kHz; 140 Hz passes at about 0.5. A 10-20 ms impact
  /// (25-50 Hz of content) passes almost whole: 12 g read of a 15 g, 10 ms pulse. The cost is
  /// delay: a group delay of 2 tau = 2.1 ms at low frequencies; a pulse that is k times the
  /// threshold is seen about 1 ms (k = 15) to 2 ms (k = 2.4) after its start at 1 kHz.
  double filter_cutoff_hz = 150.0;
  /// Vehicle mass [kg], range (0, 100]: turns the expected collective thrust into specific force.
  /// The paper's airframe: 0.536 kg.
  double mass_kg = 0.536;
  /// The IMU's position from the centre of mass, body FRD [m], each axis in [-0.5, 0.5]. At
  /// 720 deg/s, 5 cm of lever arm reads 7.9 m/s^2 of centripetal acceleration.
  Eigen::Vector3d imu_position_m = Eigen::Vector3d::Zero();
  /// Velocity change above which an event is strong [m/s], range (0, 50]. The figures behind the
  /// default (CollisionDetectorScenarioTest prints them): the shipped 0.5 m/s wall hit integrates
  /// 0.72 m/s (about (1 + e) v for the bumpers' e = 0.5) and tilts the vehicle about 40 deg
  /// without a controller, a hit the recovery controller takes directly; the 2.0 m/s hit
  /// integrates 1.26 m/s, a lower bound because the accelerometer clips at 16 g for 6 samples of
  /// its 10 ms, and rolls the vehicle past 90 deg (the paper's vehicle: about 180 deg), the case
  /// IDLING is for. 1.0 m/s lies between them, 40 % above the first and 20 % below the second,
  /// and stands for an unclipped hit at about 0.7 m/s.
  double strong_delta_v_m_s = 1.0;
  /// Peak horizontal residual above which an event is strong [m/s^2], range (0, inf]. Off by
  /// default: with the bumpers the peak grows like the impact speed, as delta_v does, but it
  /// saturates at the accelerometer's range (16 g, reached at about 0.55 m/s) and so tells less.
  double strong_peak_m_s2 = std::numeric_limits<double>::infinity();
  /// Longest step integrated [s], range (0, 1]: a longer gap between samples is integrated as this
  /// long and counted; the rate difference across a gap is not taken as angular acceleration.
  double max_dt_s = 0.02;
};

/// One collision event: the one in progress, or else the last one.
struct CollisionEvent {
  std::int64_t onset_ns = 0;  ///< time of the sample that detected it [ns]
  std::int64_t end_ns = 0;    ///< time of the sample that ended it (0 while active) [ns]
  /// Peak horizontal residual over the event [m/s^2] (a lower bound if clipped).
  double peak_m_s2 = 0.0;
  /// |delta_v_world_m_s| [m/s]: the velocity change the residual integrates over the event.
  double delta_v_m_s = 0.0;
  /// Integral of the horizontal world residual while above the integration threshold, world NED
  /// x, y [m/s]; includes the rise just before the onset.
  Eigen::Vector2d delta_v_world_m_s = Eigen::Vector2d::Zero();
  /// Unit horizontal vector, world NED x, y: the direction of the push the vehicle received (away
  /// from the obstacle), from delta_v; at the onset sample from the residual itself.
  Eigen::Vector2d direction_world = Eigen::Vector2d::Zero();
  std::uint32_t samples_above = 0;    ///< samples above the threshold (or clipped)
  std::uint32_t clipped_samples = 0;  ///< samples whose accelerometer clipped
  bool strong = false;                ///< delta_v or the peak passed its strong threshold
};

struct CollisionState {
  bool detected = false;  ///< a new event started at this sample (edge)
  /// The event became strong at this sample (edge; may coincide with `detected`).
  bool became_strong = false;
  bool active = false;  ///< an event is in progress (from the onset until the hold has passed)
  /// This sample is above the detection threshold or clipped.
  bool above_threshold = false;
  /// This sample is above the integration threshold or clipped: the contact is still pushing.
  /// Inside an event, its falling edge is the "contact has ended" of the mode logic.
  bool in_contact = false;
  /// Filtered residual specific force in world NED [m/s^2]; x, y feed eq. 12.
  Eigen::Vector3d residual_world_m_s2 = Eigen::Vector3d::Zero();
  double horizontal_residual_m_s2 = 0.0;  ///< || residual x, y || [m/s^2]
  /// The angular acceleration used for the lever arm, backward difference of the rate [rad/s^2].
  Eigen::Vector3d angular_accel_rad_s2 = Eigen::Vector3d::Zero();
  CollisionEvent event;  ///< the event in progress, else the last one (all zero before the first)
  std::uint64_t events = 0;         ///< events detected
  std::uint64_t strong_events = 0;  ///< events that became strong
  std::uint64_t samples = 0;        ///< samples given to update()
  std::uint64_t clipped_samples = 0;
  /// Samples not processed: not newer than the last processed one.
  std::uint64_t time_faults = 0;
  std::uint64_t time_gaps = 0;       ///< steps longer than max_dt_s, integrated as max_dt_s
  std::uint64_t invalid_inputs = 0;  ///< samples not processed: a non-finite input
  std::int64_t time_ns = 0;          ///< time of the last processed sample [ns]
};

class CollisionDetector {
 public:
  explicit CollisionDetector(const CollisionDetectorConfig& config = {}) noexcept;

  /// Processes one IMU sample.
  /// sample: body-frame sample after the mounting calibration (ImuMounting::toBodySample);
  ///   accel at the IMU [m/s^2], its clipping flag counts as above the threshold.
  /// q_world_from_body: the estimated attitude (AttitudeEstimate), unit norm.
  /// rate_rad_s: the estimated body rate, gyro minus bias [rad/s]; differentiated here for the
  ///   lever arm's angular acceleration.
  /// expected_thrust_n: the collective thrust the motors produce at this sample, sum of T_i [N],
  ///   >= 0 (negative is taken as 0): from the motor commands through a motor-lag model or from
  ///   the reported motor speeds (T = kT w^2). An error of dT shows as dT / m times the sine of
  ///   the tilt in the horizontal residual.
  /// A sample not newer than the last processed one, or with a non-finite input, is not
  /// processed (counted); the edges are then false and the rest of the state is kept.
  const CollisionState& update(const ImuSample& sample, const Eigen::Quaterniond& q_world_from_body,
                               const Eigen::Vector3d& rate_rad_s,
                               double expected_thrust_n) noexcept;

  /// The same with the attitude and rate of an AttitudeEstimate.
  const CollisionState& update(const ImuSample& sample, const AttitudeEstimate& estimate,
                               double expected_thrust_n) noexcept {
    return update(sample, estimate.q_world_from_body, estimate.rate_rad_s, expected_thrust_n);
  }

  /// Forgets the filters, the rate history and any event in progress (e.g. on disarm); the next
  /// sample starts afresh. Counters and the last event are kept.
  void reset() noexcept;

  [[nodiscard]] const CollisionState& state() const noexcept { return state_; }
  /// An event is in progress.
  [[nodiscard]] bool active() const noexcept { return state_.active; }
  /// The event in progress (or the last one) is strong: the vehicle goes through IDLING.
  [[nodiscard]] bool strong() const noexcept { return state_.event.strong; }
  [[nodiscard]] const CollisionDetectorConfig& config() const noexcept { return config_; }

 private:
  Eigen::Vector3d angularAcceleration(const Eigen::Vector3d& rate_rad_s, double dt_s) noexcept;
  void filter(const Eigen::Vector3d& residual_world_m_s2, double dt_s) noexcept;
  void track(const ImuSample& sample, double dt_s) noexcept;

  CollisionDetectorConfig config_;
  CollisionState state_;
  bool have_time_ = false;  // a sample has been processed
  // The last two rates (t - 1, t - 2), the step between them, and how many of them are valid.
  Eigen::Vector3d rate_m1_rad_s_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_m2_rad_s_ = Eigen::Vector3d::Zero();
  double last_dt_s_ = 0.0;
  int rate_history_ = 0;
  Eigen::Vector3d input_m_s2_ = Eigen::Vector3d::Zero();   // last unfiltered residual, world
  Eigen::Vector3d stage1_m_s2_ = Eigen::Vector3d::Zero();  // first low-pass stage, world
  double tau_s_ = 0.0;                                     // time constant of each stage [s]
  std::int64_t hold_ns_ = 0;
  std::int64_t last_above_ns_ = 0;  // last sample above the threshold [ns]
  Eigen::Vector2d pre_onset_dv_m_s_ = Eigen::Vector2d::Zero();  // rise before an onset [m/s]
};

}  // namespace qrecover::estimation
