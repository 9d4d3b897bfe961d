#include "tools/plant/PrescribedMotion.hpp"

#include <cmath>

namespace qrecover::plant {

namespace {
constexpr double kTwoPi = 2.0 * 3.14159265358979323846;
}

Eigen::Quaterniond quaternionFromEuler(double roll_rad, double pitch_rad, double yaw_rad) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch_rad, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll_rad, Eigen::Vector3d::UnitX()));
}

HoverMotion::HoverMotion(const Eigen::Vector3d& position_m, double roll_rad, double pitch_rad,
                         double yaw_rad) {
  sample_.state.position_m = position_m;
  sample_.state.q_world_from_body = quaternionFromEuler(roll_rad, pitch_rad, yaw_rad);
}

KinematicSample HoverMotion::at(double /*t_s*/) const {
  return sample_;
}

Eigen::Vector2d TiltSweepMotion::rollPitchAt(double t_s) const {
  return {params_.roll_amplitude_rad * std::sin(kTwoPi * params_.roll_frequency_hz * t_s),
          params_.pitch_amplitude_rad * std::sin(kTwoPi * params_.pitch_frequency_hz * t_s)};
}

KinematicSample TiltSweepMotion::at(double t_s) const {
  const double wr = kTwoPi * params_.roll_frequency_hz;
  const double wp = kTwoPi * params_.pitch_frequency_hz;
  const double phi = params_.roll_amplitude_rad * std::sin(wr * t_s);
  const double phi_d = params_.roll_amplitude_rad * wr * std::cos(wr * t_s);
  const double phi_dd = -params_.roll_amplitude_rad * wr * wr * std::sin(wr * t_s);
  const double th = params_.pitch_amplitude_rad * std::sin(wp * t_s);
  const double th_d = params_.pitch_amplitude_rad * wp * std::cos(wp * t_s);
  const double th_dd = -params_.pitch_amplitude_rad * wp * wp * std::sin(wp * t_s);
  KinematicSample s;
  s.state.position_m = params_.position_m;
  s.state.q_world_from_body = quaternionFromEuler(phi, th, params_.yaw_rad);
  const double c = std::cos(phi);
  const double sn = std::sin(phi);
  s.state.rate_rad_s = {phi_d, th_d * c, -th_d * sn};
  s.angular_accel_body_rad_s2 = {phi_dd, th_dd * c - th_d * phi_d * sn,
                                 -th_dd * sn - th_d * phi_d * c};
  return s;
}

}  // namespace qrecover::plant
