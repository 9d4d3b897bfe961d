#include "estimation/RotorDragObserver.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover::estimation {

RotorDragObserver::RotorDragObserver(const RotorDragObserverConfig& config) noexcept
    : config_(config), cos_max_tilt_(std::cos(config.max_tilt_rad)) {
  if (enabled()) {
    const double mu = config_.drag_per_s;
    const double w = config_.bandwidth_rad_s;
    // mu (1 + L) = 2 zeta w_n; a drag already faster than that needs no velocity correction.
    velocity_gain_ = std::max(0.0, 2.0 * config_.damping * w / mu - 1.0);
    tilt_gain_per_s_ = w * w / mu;
  }
}

void RotorDragObserver::integrate(const Eigen::Quaterniond& q_world_from_body,
                                  const Eigen::Vector3d& f_body, double dt_s) noexcept {
  Eigen::Vector3d& v = velocity_world_m_s_;
  v += dt_s * (q_world_from_body * f_body + Eigen::Vector3d(0.0, 0.0, kGravity_m_s2));
  // Nothing measures the vertical speed; let it fade rather than drift with the accelerometer's
  // bias.
  v.z() -= dt_s / config_.vertical_decay_s * v.z();
  const double limit = config_.max_speed_m_s;
  v = v.cwiseMax(-limit).cwiseMin(limit);
}

void RotorDragObserver::propagate(const Eigen::Quaterniond& q_world_from_body,
                                  const Eigen::Vector3d& f_body, double dt_s) noexcept {
  tilt_valid_ = false;
  if (f_body.allFinite()) {
    integrate(q_world_from_body, f_body, dt_s);
  }
}

Eigen::Vector2d RotorDragObserver::modelInPlane(
    const Eigen::Quaterniond& q_world_from_body) const noexcept {
  const Eigen::Vector3d v_body = q_world_from_body.conjugate() * velocity_world_m_s_;
  // The rotors' drag turns with their speed, w ~ sqrt(thrust per unit mass) = sqrt(|f_z|).
  const double loading = std::clamp(thrust_per_kg_ / kGravity_m_s2, 0.25, 4.0);
  const double d =
      config_.drag_per_s * std::sqrt(loading) + config_.quadratic_drag_per_m * v_body.norm();
  return -d * v_body.head<2>();
}

Eigen::Vector2d RotorDragObserver::innovation(const Eigen::Quaterniond& q_world_from_body,
                                              const Eigen::Vector3d& f_body) const noexcept {
  return f_body.head<2>() - modelInPlane(q_world_from_body);
}

Eigen::Vector3d RotorDragObserver::fuse(const Eigen::Quaterniond& q_world_from_body,
                                        const Eigen::Vector3d& f_body, double dt_s) noexcept {
  const double alpha = std::min(1.0, dt_s / config_.thrust_filter_s);
  thrust_per_kg_ += alpha * (std::abs(f_body.z()) - thrust_per_kg_);
  // The rotor plane's specific force the model expects, and what it missed.
  const Eigen::Vector2d model = modelInPlane(q_world_from_body);
  const Eigen::Vector2d innovation = f_body.head<2>() - model;
  // Propagate with the model, pulled toward the measured velocity by L; the thrust axis (z) reads
  // the thrust, which the model does not know: take it as measured.
  const Eigen::Vector2d in_plane = model - velocity_gain_ * innovation;
  integrate(q_world_from_body, Eigen::Vector3d(in_plane.x(), in_plane.y(), f_body.z()), dt_s);

  // The innovation is (to first order) the error of the estimated gravity's in-plane part; the
  // error of a rotated vector is normal to it, which gives its z part.
  const Eigen::Vector3d up_body = q_world_from_body.conjugate() * Eigen::Vector3d(0.0, 0.0, -1.0);
  tilt_valid_ = -up_body.z() >= cos_max_tilt_;
  if (!tilt_valid_) {
    return Eigen::Vector3d::Zero();
  }
  const Eigen::Vector3d gravity_body = -kGravity_m_s2 * up_body;
  const double z =
      -(gravity_body.x() * innovation.x() + gravity_body.y() * innovation.y()) / gravity_body.z();
  const Eigen::Vector3d gravity_error(innovation.x(), innovation.y(), z);
  return gravity_body.cross(gravity_error) / (kGravity_m_s2 * kGravity_m_s2);
}

}  // namespace qrecover::estimation
