#include "tools/plant/Scene.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

namespace qrecover::plant {

std::vector<ContactFeature> vehicleContactFeatures(const MotorParams& motor,
                                                   const ContactParams& contact,
                                                   const Eigen::Vector3d& cg_offset_body_m) {
  std::vector<ContactFeature> features;
  const double ring_z = contact.ring_z_m.value_or(motor.rotor_plane_z_m);
  for (int i = 0; i < 4; ++i) {
    Eigen::Vector3d center = motorPositionBody(motor, i);
    center.z() = ring_z;
    features.push_back({center, contact.ring_radius_m});
  }
  features.push_back({Eigen::Vector3d(0.0, 0.0, -0.045), 0.0});  // top of the battery
  features.push_back({Eigen::Vector3d(0.0, 0.0, 0.025), 0.0});   // bottom of the body
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector3d m = motorPositionBody(motor, i);
    features.push_back({m + Eigen::Vector3d(0.0, 0.0, -0.015), 0.0});  // top of the motor bell
    features.push_back({m + Eigen::Vector3d(0.0, 0.0, 0.030), 0.0});   // underside of the arm
  }
  for (ContactFeature& f : features) {
    f.center_body_m -= cg_offset_body_m;  // the frame's geometry seen from the true CG
  }
  return features;
}

ContactModel::ContactModel(const ContactParams& params, std::vector<ContactFeature> features,
                           Scene scene)
    : params_(params),
      features_(std::move(features)),
      scene_(std::move(scene)),
      u_(huntCrossleyDampingRatio(params.restitution)),
      episode_damping_(features_.size() * scene_.planes.size(), -1.0) {}

ContactModel::Touch ContactModel::touch(const RigidBodyState& state, const Eigen::Matrix3d& r,
                                        const ContactFeature& feature, const Plane& plane) const {
  const Eigen::Vector3d& n = plane.normal;
  Eigen::Vector3d p = state.position_m + r * feature.center_body_m;
  if (feature.ring_radius_m > 0.0) {
    const Eigen::Vector3d axis = r.col(2);
    const Eigen::Vector3d in_plane = n - n.dot(axis) * axis;
    const double norm = in_plane.norm();
    if (norm > 1e-9) {
      p -= feature.ring_radius_m * in_plane / norm;  // the ring's deepest point
    }
  }
  const Eigen::Vector3d lever = p - state.position_m;
  const Eigen::Vector3d v = state.velocity_m_s + (r * state.rate_rad_s).cross(lever);
  return Touch{-(p - plane.point_m).dot(n), -v.dot(n), p, v};
}

ContactReport ContactModel::evaluate(const RigidBodyState& state) const {
  ContactReport report;
  const Eigen::Matrix3d r = state.q_world_from_body.toRotationMatrix();
  Eigen::Vector3d torque_world = Eigen::Vector3d::Zero();
  std::size_t index = 0;
  for (const Plane& plane : scene_.planes) {
    for (const ContactFeature& feature : features_) {
      const double latched = episode_damping_[index++];
      const Touch t = touch(state, r, feature, plane);
      if (t.depth_m <= 0.0) {
        continue;
      }
      const double damping =
          latched >= 0.0 ? latched : u_ / std::max(t.rate_m_s, params_.min_impact_speed_m_s);
      const double f_n =
          huntCrossleyForce(params_, damping * params_.stiffness, t.depth_m, t.rate_m_s);
      // Coulomb friction against the tangential velocity, linear below the slip speed.
      const Eigen::Vector3d v_t =
          t.point_velocity - t.point_velocity.dot(plane.normal) * plane.normal;
      const double slip = std::max(v_t.norm(), params_.slip_speed_m_s);
      const Eigen::Vector3d f = f_n * plane.normal - params_.friction * f_n * v_t / slip;
      report.wrench.force_world_n += f;
      torque_world += (t.point_world - state.position_m).cross(f);
      report.active = true;
      ++report.active_count;
      report.max_penetration_m = std::max(report.max_penetration_m, t.depth_m);
    }
  }
  report.wrench.torque_body_n_m = r.transpose() * torque_world;
  return report;
}

void ContactModel::updateEpisodes(const RigidBodyState& state) {
  const Eigen::Matrix3d r = state.q_world_from_body.toRotationMatrix();
  std::size_t index = 0;
  for (const Plane& plane : scene_.planes) {
    for (const ContactFeature& feature : features_) {
      double& damping = episode_damping_[index++];
      const Touch t = touch(state, r, feature, plane);
      if (t.depth_m <= 0.0) {
        damping = -1.0;  // the episode is over
      } else if (damping < 0.0) {
        damping = u_ / std::max(t.rate_m_s, params_.min_impact_speed_m_s);  // first contact
      }
    }
  }
}

}  // namespace qrecover::plant
