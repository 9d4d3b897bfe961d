#include "estimation/CollisionDetector.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "estimation/ImuMounting.hpp"

namespace qrecover::estimation {

namespace {

bool finite(const Eigen::Vector3d& v) noexcept {
  return std::isfinite(v.x()) && std::isfinite(v.y()) && std::isfinite(v.z());
}

bool finite(const Eigen::Quaterniond& q) noexcept {
  return std::isfinite(q.w()) && std::isfinite(q.x()) && std::isfinite(q.y()) &&
         std::isfinite(q.z()) && q.squaredNorm() > 0.0;
}

}  // namespace

CollisionDetector::CollisionDetector(const CollisionDetectorConfig& config) noexcept
    : config_(config) {
  // Each stage's corner f_c is 1 / (2 pi tau); a non-positive corner means no filter.
  tau_s_ = config_.filter_cutoff_hz > 0.0
               ? 1.0 / (2.0 * std::numbers::pi * config_.filter_cutoff_hz)
               : 0.0;
  hold_ns_ = std::llround(std::max(config_.hold_s, 0.0) * 1e9);
}

void CollisionDetector::reset() noexcept {
  have_time_ = false;
  rate_history_ = 0;
  input_m_s2_.setZero();
  stage1_m_s2_.setZero();
  pre_onset_dv_m_s_.setZero();
  state_.active = false;
  state_.detected = false;
  state_.became_strong = false;
  state_.above_threshold = false;
  state_.in_contact = false;
  state_.residual_world_m_s2.setZero();
  state_.horizontal_residual_m_s2 = 0.0;
  state_.angular_accel_rad_s2.setZero();
}

const CollisionState& CollisionDetector::update(const ImuSample& sample,
                                                const Eigen::Quaterniond& q_world_from_body,
                                                const Eigen::Vector3d& rate_rad_s,
                                                double expected_thrust_n) noexcept {
  ++state_.samples;
  state_.detected = false;
  state_.became_strong = false;
  if (!finite(sample.accel_m_s2) || !finite(rate_rad_s) || !finite(q_world_from_body) ||
      !std::isfinite(expected_thrust_n)) {
    ++state_.invalid_inputs;
    return state_;
  }
  if (have_time_ && sample.time_ns <= state_.time_ns) {
    ++state_.time_faults;
    return state_;
  }

  double dt_s = 0.0;
  if (have_time_) {
    dt_s = static_cast<double>(sample.time_ns - state_.time_ns) * 1e-9;
    if (dt_s > config_.max_dt_s) {
      // Across a gap the rate difference is not an angular acceleration.
      ++state_.time_gaps;
      dt_s = config_.max_dt_s;
      rate_history_ = 0;
    }
  }
  const Eigen::Vector3d angular_accel_rad_s2 = angularAcceleration(rate_rad_s, dt_s);
  state_.angular_accel_rad_s2 = angular_accel_rad_s2;

  // f_cg = f_imu - alpha x r - w x (w x r): the IMU's lever arm.
  Eigen::Vector3d residual_body = specificForceAtCentreOfMass(
      sample.accel_m_s2, rate_rad_s, angular_accel_rad_s2, config_.imu_position_m);
  // Minus the thrust's specific force (0, 0, -T/m) in FRD.
  residual_body.z() += std::max(expected_thrust_n, 0.0) / config_.mass_kg;
  // eq. 11 applied to the residual (gravity has no horizontal part, so eq. 12 is unchanged by it).
  const Eigen::Vector3d residual_world = q_world_from_body.normalized() * residual_body;

  filter(residual_world, dt_s);
  have_time_ = true;
  state_.time_ns = sample.time_ns;
  track(sample, dt_s);
  return state_;
}

Eigen::Vector3d CollisionDetector::angularAcceleration(const Eigen::Vector3d& rate_rad_s,
                                                       double dt_s) noexcept {
  Eigen::Vector3d alpha = Eigen::Vector3d::Zero();
  if (rate_history_ >= 2) {
    // The three-point backward difference for uneven steps h1 = t1 - t0, h2 = t2 - t1: exact for
    // a rate quadratic in time, so no half-step lag (a two-point difference lags by h / 2, which
    // at the 1000 rad/s^2 per 10 ms of a motor step on a 5 cm lever arm is about 0.25 g).
    const double h1 = last_dt_s_;
    const double h2 = dt_s;
    alpha = rate_m2_rad_s_ * (h2 / (h1 * (h1 + h2))) - rate_m1_rad_s_ * ((h1 + h2) / (h1 * h2)) +
            rate_rad_s * ((h1 + 2.0 * h2) / (h2 * (h1 + h2)));
  } else if (rate_history_ == 1) {
    alpha = (rate_rad_s - rate_m1_rad_s_) / dt_s;
  }
  rate_m2_rad_s_ = rate_m1_rad_s_;
  rate_m1_rad_s_ = rate_rad_s;
  last_dt_s_ = dt_s;
  rate_history_ = std::min(rate_history_ + 1, 2);
  return alpha;
}

void CollisionDetector::filter(const Eigen::Vector3d& residual_world_m_s2, double dt_s) noexcept {
  if (tau_s_ <= 0.0) {
    state_.residual_world_m_s2 = residual_world_m_s2;
  } else {
    // The filter starts from zero (nothing pushes before the first sample, whose dt is 0), so a
    // single odd first sample cannot raise an event.
    // Two first-order stages 1 / (tau s + 1), each discretised by the bilinear (Tustin)
    // transform: y += b (x + x_prev - 2 y), b = dt / (2 tau + dt). Its zero at the Nyquist
    // frequency is what takes out rotor vibration aliased near it (a step-invariant stage would
    // pass 0.44 of it at 1 kHz and 150 Hz).
    const double b = dt_s / (2.0 * tau_s_ + dt_s);
    const Eigen::Vector3d stage1_before = stage1_m_s2_;
    stage1_m_s2_ += b * (residual_world_m_s2 + input_m_s2_ - 2.0 * stage1_m_s2_);
    state_.residual_world_m_s2 +=
        b * (stage1_m_s2_ + stage1_before - 2.0 * state_.residual_world_m_s2);
    input_m_s2_ = residual_world_m_s2;
  }
  state_.horizontal_residual_m_s2 = state_.residual_world_m_s2.head<2>().norm();
}

void CollisionDetector::track(const ImuSample& sample, double dt_s) noexcept {
  const double h = state_.horizontal_residual_m_s2;
  const Eigen::Vector2d residual_h = state_.residual_world_m_s2.head<2>();
  const bool clipped = sample.accel_clipped;
  // eq. 12 on the residual; a clipped accelerometer is a collision for sure.
  const bool above = clipped || h > config_.threshold_m_s2;
  const bool contact = clipped || h > config_.integration_threshold_m_s2;
  state_.above_threshold = above;
  state_.in_contact = contact;
  if (clipped) {
    ++state_.clipped_samples;
  }
  const Eigen::Vector2d dv_step =
      contact ? Eigen::Vector2d(residual_h * dt_s) : Eigen::Vector2d(Eigen::Vector2d::Zero());

  CollisionEvent& event = state_.event;
  if (!state_.active) {
    // The pulse's rise above the integration threshold belongs to the event it may become.
    pre_onset_dv_m_s_ = contact ? Eigen::Vector2d(pre_onset_dv_m_s_ + dv_step)
                                : Eigen::Vector2d(Eigen::Vector2d::Zero());
    if (!above) {
      return;
    }
    event = CollisionEvent{};
    event.onset_ns = state_.time_ns;
    event.delta_v_world_m_s = pre_onset_dv_m_s_;
    pre_onset_dv_m_s_.setZero();
    state_.active = true;
    state_.detected = true;
    ++state_.events;
  } else {
    event.delta_v_world_m_s += dv_step;
  }

  if (above) {
    ++event.samples_above;
    last_above_ns_ = state_.time_ns;
  }
  if (clipped) {
    ++event.clipped_samples;
  }
  event.peak_m_s2 = std::max(event.peak_m_s2, h);
  event.delta_v_m_s = event.delta_v_world_m_s.norm();
  if (event.delta_v_m_s > 1e-9) {
    event.direction_world = event.delta_v_world_m_s / event.delta_v_m_s;
  } else if (h > 0.0) {
    event.direction_world = residual_h / h;
  }
  if (!event.strong && (event.delta_v_m_s >= config_.strong_delta_v_m_s ||
                        event.peak_m_s2 >= config_.strong_peak_m_s2)) {
    event.strong = true;
    state_.became_strong = true;
    ++state_.strong_events;
  }
  // The hold: re-arm once the residual has stayed at or below the threshold for hold_s.
  if (!above && state_.time_ns - last_above_ns_ >= hold_ns_) {
    state_.active = false;
    event.end_ns = state_.time_ns;
  }
}

}  // namespace qrecover::estimation
