#include "tools/plant/ScenarioPlant.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace qrecover::plant {

Scene sceneOf(const Scenario& scenario) {
  Scene scene;
  scene.planes = scenario.walls;
  if (scenario.ground) {
    scene.planes.push_back(Scene::ground());
  }
  return scene;
}

namespace {

// Distance from the plane to the vehicle's nearest contact feature at `state` [m].
double clearance(const Scenario& s, const RigidBodyState& state, const Plane& plane) {
  const Eigen::Matrix3d r = state.q_world_from_body.toRotationMatrix();
  double nearest = std::numeric_limits<double>::infinity();
  for (const ContactFeature& f :
       vehicleContactFeatures(s.physics.motor, s.physics.contact, s.physics.cg_offset_body_m)) {
    const Eigen::Vector3d c = state.position_m + r * f.center_body_m;
    const Eigen::Vector3d axis = r.col(2);
    const Eigen::Vector3d in_plane = plane.normal - plane.normal.dot(axis) * axis;
    const double reach = f.ring_radius_m * in_plane.norm();
    nearest = std::min(nearest, (c - plane.point_m).dot(plane.normal) - reach);
  }
  return nearest;
}

std::unique_ptr<PrescribedMotion> motionOf(const Scenario& s) {
  switch (s.mode) {
    case RunMode::kHover:
      return std::make_unique<HoverMotion>(s.position_m, s.attitude_rad.x(), s.attitude_rad.y(),
                                           s.attitude_rad.z());
    case RunMode::kTiltSweep:
      return std::make_unique<TiltSweepMotion>(s.tilt_sweep);
    case RunMode::kFree:
      break;
  }
  return nullptr;
}

}  // namespace

ScenarioPlant::ScenarioPlant(const Scenario& scenario, std::int64_t start_ns)
    : scenario_(scenario),
      motion_(motionOf(scenario)),
      quadrotor_(scenario.physics, sceneOf(scenario)),
      imu_(scenario.imu, scenario.imu_seed),
      clock_(scenario.imu.odr_hz, scenario.imu_odr_error_ppm, start_ns),
      sampler_(quadrotor_, imu_, clock_, start_ns),
      end_ns_(start_ns + static_cast<std::int64_t>(std::llround(scenario.duration_s * 1e9))) {
  RigidBodyState state;
  state.position_m = scenario.position_m;
  state.velocity_m_s = scenario.velocity_m_s;
  state.q_world_from_body = quaternionFromEuler(
      scenario.attitude_rad.x(), scenario.attitude_rad.y(), scenario.attitude_rad.z());
  state.rate_rad_s = scenario.rate_rad_s;
  if (scenario.impact_gap_m >= 0.0 && !scenario.walls.empty()) {
    const Plane& wall = scenario.walls.front();
    state.position_m += (scenario.impact_gap_m - clearance(scenario, state, wall)) * wall.normal;
  }
  quadrotor_.setState(state);
  // The steady state of the open-loop command: speed = command w_max V / V_nominal, with the
  // voltage that load gives (a few fixed-point passes converge, the sag is small).
  command_ = scenario.hover_command ? quadrotor_.hoverCommand() : scenario.command;
  for (int pass = 0; pass < 5; ++pass) {
    if (scenario.hover_command) {
      command_ = quadrotor_.hoverCommand();
    }
    const double speed = command_ * scenario.physics.motor.maxSpeedRadS() *
                         quadrotor_.batteryVoltageV() / scenario.physics.motor.nominal_voltage_v;
    quadrotor_.setMotorSpeedsRadS({speed, speed, speed, speed});
  }
  quadrotor_.setMotorCommands({command_, command_, command_, command_});
  quadrotor_.setPrescribedMotion(motion_.get());
}

}  // namespace qrecover::plant
