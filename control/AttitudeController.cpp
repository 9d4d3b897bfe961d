#include "control/AttitudeController.hpp"

#include <algorithm>
#include <cmath>

namespace qrecover::control {
namespace {

// Below this cos(tilt/2) the split's yaw is taken as 0 (exactly antiparallel thrust axes).
constexpr double kAntiparallelEps = 1e-12;
// Below this cos(tilt/2) (tilt above about 157 deg) the yaw weight fades linearly to 0: there the
// split's yaw is ill-conditioned (it is undefined at 180 deg), and mixing a noisy yaw into the
// tilt would swing the tilt command by up to yaw_weight * 360 deg between samples.
constexpr double kYawFadeCosHalfTilt = 0.2;

}  // namespace

void AttitudeController::setProportionalGain(const Eigen::Vector3d& gain_1_s, double yaw_weight) {
  gain_1_s_ = gain_1_s;
  yaw_weight_ = std::clamp(yaw_weight, 0.0, 1.0);
}

void AttitudeController::resetMemory() {
  memory_valid_ = false;
  tilt_axis_memory_.setZero();
  yaw_direction_memory_ = 1.0;
}

Eigen::Vector3d AttitudeController::update(const Eigen::Quaterniond& q) {
  // eq. 14, in body axes.
  const Eigen::Quaterniond q_err = q.normalized().conjugate() * q_des_;
  const double w = q_err.w();
  const double x = q_err.x();
  const double y = q_err.y();
  const double z = q_err.z();

  // q_err = q_tilt (x) q_yaw with q_yaw = (cy, 0, 0, sy) and q_tilt = (tw, tx, ty, 0):
  // (w, z) = tw (cy, sy), so |tw| = cos(tilt/2) = hypot(w, z).
  const double cos_half_tilt = std::hypot(w, z);
  double cy = 1.0;
  double sy = 0.0;
  if (cos_half_tilt > kAntiparallelEps) {
    cy = w / cos_half_tilt;
    sy = z / cos_half_tilt;
  }

  // Yaw sign: the short way (cy >= 0) outside the band, the previous yaw direction inside it.
  terms_.yaw_held = memory_valid_ && std::abs(cy) < band_;
  bool flip_yaw = cy < 0.0;
  if (terms_.yaw_held) {
    flip_yaw = sy * yaw_direction_memory_ < 0.0;
  } else if (cy == 0.0) {
    flip_yaw = sy < 0.0;  // exact 180 deg tie, no memory: positive yaw
  }
  if (flip_yaw) {
    cy = -cy;
    sy = -sy;
  }
  terms_.yaw_long_way = cy < 0.0;

  // q_tilt = q_err (x) q_yaw^-1; its z part is cy z - sy w = 0 by construction.
  double tw = w * cy + z * sy;
  double tx = cy * x - sy * y;
  double ty = sy * x + cy * y;

  // Tilt sign: the short way (tw >= 0) outside the band, the previous tilt axis inside it.
  terms_.tilt_held = memory_valid_ && cos_half_tilt < band_ && tilt_axis_memory_.norm() > 0.0;
  bool flip_tilt = tw < 0.0;
  if (terms_.tilt_held) {
    // Keep turning about the remembered body axis: near 180 deg the measured axis is all noise
    // (any horizontal axis is nearly as short), so only the committed one cannot chatter. Its
    // scalar sign says whether that is the short (+) or the long (-) way for this sample.
    const double dot = tx * tilt_axis_memory_.x() + ty * tilt_axis_memory_.y();
    const double sin_half_tilt = std::hypot(tx, ty);
    const Eigen::Vector2d axis = tilt_axis_memory_.normalized();
    tw = dot < 0.0 ? -std::abs(tw) : std::abs(tw);
    tx = sin_half_tilt * axis.x();
    ty = sin_half_tilt * axis.y();
    flip_tilt = false;
  } else if (tw == 0.0) {
    // Exactly 180 deg of tilt and no memory: the axis nearer body +x, then +y.
    flip_tilt = tx < 0.0 || (tx == 0.0 && ty < 0.0);
  }
  if (flip_tilt) {
    tw = -tw;
    tx = -tx;
    ty = -ty;
  }
  terms_.tilt_long_way = tw < 0.0;

  // Tilt first: only yaw_weight of the yaw error joins the tilt.
  const double yaw = 2.0 * std::atan2(sy, cy);
  const double weight = yaw_weight_ * std::min(1.0, cos_half_tilt / kYawFadeCosHalfTilt);
  const double half_weighted_yaw = 0.5 * weight * yaw;
  const double cw = std::cos(half_weighted_yaw);
  const double sw = std::sin(half_weighted_yaw);
  // q_red = q_tilt (x) (cw, 0, 0, sw), vector part.
  const Eigen::Vector3d q_red_vec{tx * cw + ty * sw, ty * cw - tx * sw, tw * sw};

  // eq. 15 with k_tau = 2 k.
  Eigen::Vector3d rate = 2.0 * gain_1_s_.cwiseProduct(q_red_vec);

  // Rate limit: roll/pitch as one vector (keeps the tilt axis), yaw alone.
  double scale = 1.0;
  for (int i = 0; i < 2; ++i) {
    if (std::abs(rate(i)) > rate_limit_rad_s_(i)) {
      scale = std::min(scale, rate_limit_rad_s_(i) / std::abs(rate(i)));
    }
  }
  rate.x() *= scale;
  rate.y() *= scale;
  rate.z() = std::clamp(rate.z(), -rate_limit_rad_s_.z(), rate_limit_rad_s_.z());

  // Remember the ways taken (physical directions, independent of the sign of q).
  if (!terms_.tilt_held && std::hypot(tx, ty) > kAntiparallelEps) {
    tilt_axis_memory_ = Eigen::Vector2d(tx, ty);
  }
  if (sy != 0.0) {
    yaw_direction_memory_ = sy > 0.0 ? 1.0 : -1.0;
  }
  memory_valid_ = true;

  terms_.tilt_rad = 2.0 * std::atan2(std::hypot(tx, ty), std::abs(tw));
  terms_.yaw_rad = yaw;
  terms_.q_err_w = std::abs(w);
  return rate;
}

Eigen::Quaterniond levelAttitudeOf(const Eigen::Quaterniond& q) {
  const Eigen::Quaterniond n = q.normalized();
  const Eigen::Vector3d z = n * Eigen::Vector3d::UnitZ();  // body z in world
  // Shortest rotation taking z to world z: (1 + c, z x e_z) normalised.
  const double c = z.z();
  Eigen::Quaterniond tilt;
  if (1.0 + c > kAntiparallelEps) {
    const Eigen::Vector3d axis = z.cross(Eigen::Vector3d::UnitZ());
    tilt = Eigen::Quaterniond(1.0 + c, axis.x(), axis.y(), axis.z()).normalized();
  } else {
    const Eigen::Vector3d x = n * Eigen::Vector3d::UnitX();  // horizontal when inverted
    tilt = Eigen::Quaterniond(0.0, x.x(), x.y(), x.z()).normalized();
  }
  return (tilt * n).normalized();
}

}  // namespace qrecover::control
