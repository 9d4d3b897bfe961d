#include "estimation/AttitudeEstimator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace qrecover::estimation {
namespace {

constexpr double kNsPerS = 1e9;

/// exp of a pure quaternion (0, v): the rotation by the angle 2|v| about v. Exact for a rate
/// constant over the step, so no coning error from the integration of one step.
Eigen::Quaterniond expPure(const Eigen::Vector3d& v) noexcept {
  const double angle2 = v.squaredNorm();
  double cosine = 0.0;
  double sinc = 0.0;  // sin(|v|) / |v|
  if (angle2 < 4e-4) {
    // |v| < 0.02 (a rate below 40 rad/s at 1 kHz): the series to the |v|^6 term is exact to
    // 1e-17 and costs no sin, cos or sqrt.
    cosine = 1.0 - angle2 / 2.0 * (1.0 - angle2 / 12.0 * (1.0 - angle2 / 30.0));
    sinc = 1.0 - angle2 / 6.0 * (1.0 - angle2 / 20.0 * (1.0 - angle2 / 42.0));
  } else {
    const double angle = std::sqrt(angle2);
    cosine = std::cos(angle);
    sinc = std::sin(angle) / angle;
  }
  const Eigen::Vector3d xyz = sinc * v;
  return {cosine, xyz.x(), xyz.y(), xyz.z()};
}

std::int64_t secondsToNs(double s) noexcept {
  return static_cast<std::int64_t>(std::llround(s * kNsPerS));
}

}  // namespace

Eigen::Quaterniond levelAttitudeFromSpecificForce(const Eigen::Vector3d& specific_force) noexcept {
  // At rest f_body = R^T (0, 0, -g) with R = Ry(pitch) Rx(roll):
  // f = g (sin(pitch), -sin(roll) cos(pitch), -cos(roll) cos(pitch)).
  const Eigen::Vector3d& f = specific_force;
  const double roll = std::atan2(-f.y(), -f.z());
  const double pitch = std::atan2(f.x(), std::hypot(f.y(), f.z()));
  const Eigen::Quaterniond q(Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  return q.normalized();
}

AttitudeEstimator::AttitudeEstimator(const AttitudeEstimatorConfig& config) noexcept
    : config_(config), drag_(config.drag) {
  // sin^2 of the limit, for limits up to 90 deg (beyond that every acute error qualifies).
  const double limit = std::min(config_.bias_learn_max_error_rad, std::numbers::pi / 2.0);
  bias_learn_max_sin2_ = limit >= std::numbers::pi / 2.0 ? 2.0 : std::sin(limit) * std::sin(limit);
}

void AttitudeEstimator::reset(const Eigen::Quaterniond& q_world_from_body,
                              const Eigen::Vector3d& gyro_bias_rad_s) noexcept {
  const double norm = q_world_from_body.norm();
  estimate_.q_world_from_body = std::isfinite(norm) && norm > 0.0 ? q_world_from_body.normalized()
                                                                  : Eigen::Quaterniond::Identity();
  const double limit = config_.gyro_bias_limit_rad_s;
  estimate_.gyro_bias_rad_s =
      gyro_bias_rad_s.allFinite()
          ? Eigen::Vector3d(gyro_bias_rad_s.cwiseMax(-limit).cwiseMin(limit))
          : Eigen::Vector3d::Zero();
  estimate_.initialised = true;
  have_time_ = false;
  boost_until_ns_ = 0;
  boost_armed_ = false;
  init_accel_sum_m_s2_.setZero();
  init_count_ = 0;
  drag_.reset();
}

const AttitudeEstimate& AttitudeEstimator::update(const ImuSample& sample,
                                                  bool collision_flagged) noexcept {
  AttitudeEstimate& e = estimate_;
  ++e.samples;
  e.accel_clipped = sample.accel_clipped;
  e.gyro_clipped = sample.gyro_clipped;
  e.accel_fused = false;
  e.drag_aided = false;
  e.boosted = false;
  if (sample.accel_clipped) {
    ++e.accel_clipped_samples;
  }
  if (sample.gyro_clipped) {
    ++e.gyro_clipped_samples;
    // A clipped rate integrates to a wrong attitude: pull it back fast once the accelerometer
    // is trusted again.
    boost_armed_ = true;
  }
  // docs/REFERENCE.md §2: the accelerometer measures gravity only when it reads about 1 g. A NaN
  // fails the comparison and is rejected too.
  const double deviation_m_s2 = std::abs(sample.accel_m_s2.norm() - kGravity_m_s2);
  // A vehicle that turns fast is not in the steady flight in which its accelerometer points at
  // gravity: tumbling after a hit with the motors at 1 g, it reads its thrust (1 g along body z,
  // which the magnitude gate passes) at a wrong direction by the whole tilt.
  const double rate_rad_s = (sample.gyro_rad_s - e.gyro_bias_rad_s).norm();
  // In flight with the drag model an acceleration is no reason to reject: the thrust along z
  // accelerates the vehicle without touching the rotor-plane reading the model explains. The
  // gate is then on what the model does not explain (a contact), and never on |f|: a gate on |f|
  // near the noise would pick the samples whose noise hides a tilt error, and bias the loop.
  const bool explained = flyingWithDrag()
                             ? sample.accel_m_s2.allFinite() &&
                                   drag_.innovation(e.q_world_from_body, sample.accel_m_s2).norm() <
                                       config_.drag.innovation_gate_m_s2
                             : deviation_m_s2 < config_.accel_gate_g * kGravity_m_s2;
  const bool accel_usable = explained && rate_rad_s < config_.accel_max_rate_rad_s &&
                            !sample.accel_clipped && !collision_flagged;
  if (!accel_usable) {
    ++e.accel_rejected_samples;
  }

  if (!e.initialised) {
    initialiseFrom(sample, accel_usable);
  } else if (!have_time_) {
    // The first sample after a reset only sets the time reference: there is no step yet.
    have_time_ = true;
    e.time_ns = sample.time_ns;
    last_fused_ns_ = sample.time_ns;
  } else if (sample.time_ns <= e.time_ns || !sample.gyro_rad_s.allFinite()) {
    // A repeated, out-of-order or invalid sample has no step to integrate; the reference time
    // stays where it was, so the next good sample integrates the whole interval.
    ++e.time_faults;
  } else {
    double dt_s = static_cast<double>(sample.time_ns - e.time_ns) / kNsPerS;
    if (dt_s > config_.max_dt_s) {
      ++e.time_gaps;
      dt_s = config_.max_dt_s;
      boost_armed_ = true;
    }
    e.time_ns = sample.time_ns;
    integrate(sample, accel_usable, dt_s);
  }
  refreshOutputs(sample);
  return e;
}

void AttitudeEstimator::initialiseFrom(const ImuSample& sample, bool accel_usable) noexcept {
  if (!accel_usable) {
    return;
  }
  init_accel_sum_m_s2_ += sample.accel_m_s2;
  ++init_count_;
  if (init_count_ < std::max<std::uint32_t>(config_.init_samples, 1U)) {
    return;
  }
  estimate_.q_world_from_body = levelAttitudeFromSpecificForce(init_accel_sum_m_s2_);
  estimate_.initialised = true;
  estimate_.time_ns = sample.time_ns;
  have_time_ = true;
  last_fused_ns_ = sample.time_ns;
  init_accel_sum_m_s2_.setZero();
  init_count_ = 0;
}

Eigen::Vector3d AttitudeEstimator::tiltError(const ImuSample& sample, double dt_s,
                                             bool& acute) noexcept {
  AttitudeEstimate& e = estimate_;
  acute = true;
  if (flyingWithDrag()) {
    // In flight the specific force is thrust and drag: its direction is not the vertical, but the
    // drag it holds measures the body's velocity (RotorDragObserver). The velocity runs on
    // through the boost, whose fast pull is Mahony's (the error after a tumble is large).
    const Eigen::Vector3d drag_error = drag_.fuse(e.q_world_from_body, sample.accel_m_s2, dt_s);
    if (drag_.tiltValid() && !e.boosted) {
      e.drag_aided = true;
      return drag_error;
    }
  } else {
    drag_.reset();  // on the ground, at rest
  }
  // Mahony: the measured and the estimated direction of the specific force at rest, in body.
  // Their cross product is the tilt error; a rotation about it moves the estimate toward the
  // measurement. It lies in the plane normal to the estimated vertical, i.e. about a horizontal
  // world axis, so it never changes yaw.
  const Eigen::Vector3d measured = sample.accel_m_s2.normalized();
  const Eigen::Vector3d estimated =
      e.q_world_from_body.conjugate() * Eigen::Vector3d(0.0, 0.0, -1.0);
  Eigen::Vector3d tilt_error = measured.cross(estimated);
  acute = measured.dot(estimated) > 0.0;
  if (!acute) {
    // |e| = sin(angle) fades toward 180 deg, where an estimate left upside down by an impact
    // would stall: beyond 90 deg correct at the full rate, about any axis normal to the
    // estimated vertical when the two are opposite.
    const double norm = tilt_error.norm();
    tilt_error = norm > 1e-6 ? Eigen::Vector3d(tilt_error / norm) : estimated.unitOrthogonal();
  }
  return tilt_error;
}

void AttitudeEstimator::integrate(const ImuSample& sample, bool accel_usable,
                                  double dt_s) noexcept {
  AttitudeEstimate& e = estimate_;
  const std::int64_t now_ns = sample.time_ns;
  Eigen::Vector3d correction_rad_s = Eigen::Vector3d::Zero();
  if (accel_usable) {
    // In flight the drag model's velocity ran on through the rejection (a manoeuvre, a hit, a
    // tumble) and the gyro carried the attitude, so the drag correction stays true. Mahony's
    // boost would pull the tilt onto the thrust axis, which reads level whatever the vehicle's
    // lean, and leave the loop holding a wrong level until the slow drag loop undoes it
    // (docs/VEHICLE.md §9). Only a clipped gyro or a gap (boost_armed_) is boosted there.
    const bool long_rejection =
        now_ns - last_fused_ns_ > secondsToNs(config_.boost_after_rejection_s) && !flyingWithDrag();
    if (boost_armed_ || long_rejection) {
      boost_until_ns_ = now_ns + secondsToNs(config_.boost_duration_s);
      boost_armed_ = false;
    }
    e.boosted = now_ns < boost_until_ns_;
    bool acute = true;
    const Eigen::Vector3d tilt_error = tiltError(sample, dt_s, acute);
    // The bias learns from small steady errors only, never from a transient or a boost. The
    // angle is below the limit when |e| = sin(angle) is and the angle is acute.
    const bool small_error = acute && tilt_error.squaredNorm() < bias_learn_max_sin2_;
    if (!e.boosted && small_error) {
      const double limit = config_.gyro_bias_limit_rad_s;
      e.gyro_bias_rad_s =
          (e.gyro_bias_rad_s - config_.ki * dt_s * tilt_error).cwiseMax(-limit).cwiseMin(limit);
    }
    const double gain =
        e.boosted ? config_.boost_kp : (e.drag_aided ? drag_.tiltGain() : config_.kp);
    correction_rad_s = gain * tilt_error;
    e.accel_fused = true;
    last_fused_ns_ = now_ns;
  } else if (drag_.enabled()) {
    // A hit, a tumble, a hard manoeuvre: the accelerometer still measures the velocity's change.
    drag_.propagate(e.q_world_from_body, sample.accel_m_s2, dt_s);
  }
  const Eigen::Vector3d omega_rad_s = sample.gyro_rad_s - e.gyro_bias_rad_s + correction_rad_s;
  // q' = q (x) (0, w/2): the exact step for a body rate constant over dt.
  e.q_world_from_body = (e.q_world_from_body * expPure(0.5 * dt_s * omega_rad_s)).normalized();
  e.velocity_world_m_s = drag_.velocityWorld();
}

void AttitudeEstimator::refreshOutputs(const ImuSample& sample) noexcept {
  // A non-finite reading keeps the last output rather than spread a NaN downstream.
  AttitudeEstimate& e = estimate_;
  if (sample.gyro_rad_s.allFinite()) {
    e.rate_rad_s = sample.gyro_rad_s - e.gyro_bias_rad_s;
  }
  if (sample.accel_m_s2.allFinite()) {
    // Paper eq. 11: the specific force rotated into the world plus gravity.
    e.accel_world_m_s2 =
        e.q_world_from_body * sample.accel_m_s2 + Eigen::Vector3d(0.0, 0.0, kGravity_m_s2);
  }
}

}  // namespace qrecover::estimation
