#pragma once
// The world the vehicle can hit, and where the vehicle can touch it. Pure; the scene's planes and
// the contact episodes are sized at construction, evaluation allocates nothing.
//
// Scene: planes given by a point and an outward unit normal (pointing into free space): any
// number of walls, and the ground z = 0 with normal -z (up in NED).
// Vehicle: the four bumper rings (circles of ring_radius_m around each motor axis, in the rotor
// plane; axis body z) and frame points: the top of the battery, the bottom of the body, the top
// of each motor bell and the underside of each arm at the motor. For a circle against a plane the
// deepest point is analytic: c - r (n - (n.a) a) / |n - (n.a) a|, a the ring's axis.
//
// Each (feature, plane) pair is one contact with its own Hunt-Crossley episode (Contact.hpp): it
// starts when the feature first penetrates the plane, latching lambda = u k / v_i from the
// penetration rate then, and ends when the feature leaves the plane. The force acts AT the
// contact point: force plus (p - cg) x F, so an off-centre hit rolls and pitches the vehicle.
#include <Eigen/Core>
#include <vector>

#include "tools/plant/Contact.hpp"
#include "tools/plant/Motor.hpp"
#include "tools/plant/RigidBody.hpp"

namespace qrecover::plant {

struct Plane {
  Eigen::Vector3d point_m = Eigen::Vector3d::Zero();   ///< any point of the plane, world [m]
  Eigen::Vector3d normal = -Eigen::Vector3d::UnitZ();  ///< outward unit normal, world
};

struct Scene {
  std::vector<Plane> planes;

  /// The ground z = 0, normal up (-z in NED).
  static Plane ground() { return Plane{Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitZ()}; }
  /// A plane through `point_m` with outward normal `normal` (normalised here).
  static Plane wall(const Eigen::Vector3d& point_m, const Eigen::Vector3d& normal) {
    return Plane{point_m, normal.normalized()};
  }
};

/// One place on the vehicle that can touch a plane: a point (radius 0) or a ring about body z.
struct ContactFeature {
  Eigen::Vector3d center_body_m = Eigen::Vector3d::Zero();  ///< body FRD [m]
  double ring_radius_m = 0.0;                               ///< 0 = a point
};

/// The default geometry: four rings (indices 0..3 = motors 1..4) at contact.ring_z_m (default:
/// the rotor plane), then the frame points; each relative to the CG, which sits at
/// `cg_offset_body_m` from the frame's reference point (body FRD).
std::vector<ContactFeature> vehicleContactFeatures(
    const MotorParams& motor, const ContactParams& contact,
    const Eigen::Vector3d& cg_offset_body_m = Eigen::Vector3d::Zero());

/// What the contacts did at one state.
struct ContactReport {
  Wrench wrench;                   ///< force (world) and torque about the CG (body) of all contacts
  bool active = false;             ///< some feature penetrates some plane
  double max_penetration_m = 0.0;  ///< deepest penetration over all contacts [m]
  int active_count = 0;
};

class ContactModel {
 public:
  ContactModel(const ContactParams& params, std::vector<ContactFeature> features, Scene scene);

  /// The contacts' wrench at `state`. Episodes not yet started use the present penetration rate
  /// as v_i (inside RK4 stages); started ones their latched lambda.
  [[nodiscard]] ContactReport evaluate(const RigidBodyState& state) const;
  /// Starts and ends episodes at `state` (call after each integration step).
  void updateEpisodes(const RigidBodyState& state);

  [[nodiscard]] const Scene& scene() const { return scene_; }
  [[nodiscard]] const ContactParams& params() const { return params_; }
  /// u = lambda v_i / k of this restitution (Contact.hpp).
  [[nodiscard]] double dampingRatio() const { return u_; }

 private:
  struct Touch {
    double depth_m;   // penetration, > 0 when touching [m]
    double rate_m_s;  // penetration rate d_dot [m/s]
    Eigen::Vector3d point_world;
    Eigen::Vector3d point_velocity;
  };
  [[nodiscard]] Touch touch(const RigidBodyState& state, const Eigen::Matrix3d& r,
                            const ContactFeature& feature, const Plane& plane) const;

  ContactParams params_;
  std::vector<ContactFeature> features_;
  Scene scene_;
  double u_;
  // Per (feature, plane): lambda / k of the running episode [s/m], < 0 when none.
  std::vector<double> episode_damping_;
};

}  // namespace qrecover::plant
