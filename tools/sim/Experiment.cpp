#include "tools/sim/Experiment.hpp"

#include <algorithm>
#include <cmath>

#include "tools/sim/ClosedLoopSim.hpp"

namespace qrecover::sim {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;
constexpr double kGravity = 9.80665;

}  // namespace

double tiltDeg(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d down = q.conjugate() * Eigen::Vector3d::UnitZ();
  return std::atan2(down.head<2>().norm(), down.z()) * kRadToDeg;
}

std::string ExperimentResult::modeSequence() const {
  std::string text = control::toString(control::FlightMode::kNormal);
  for (const ModeStep& step : modes) {
    text += std::string(">") + control::toString(step.to);
  }
  return text;
}

config::Config calibratedFor(config::Config config, const plant::Scenario& scenario) {
  // offset and scale in sensor axes: f_cal = scale (f_raw - offset) undoes
  // f_raw = (1 + scale_error) f + bias to first order.
  for (int i = 0; i < 3; ++i) {
    const auto k = static_cast<std::size_t>(i);
    config.imu.accel_offset_m_s2[k] = scenario.imu.accel_bias_m_s2[i];
    config.imu.accel_scale[k] = 1.0 / (1.0 + scenario.imu.accel_scale_error[i]);
  }
  return config;
}

daemon::Command levelHoverSetpoint(const config::Config& config, double yaw_rad) {
  const Eigen::Quaterniond level(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  daemon::Command setpoint{.kind = daemon::CommandKind::kSetpoint};
  setpoint.attitude_wxyz = {static_cast<float>(level.w()), static_cast<float>(level.x()),
                            static_cast<float>(level.y()), static_cast<float>(level.z())};
  setpoint.collective_thrust = static_cast<float>(config.airframe.mass_kg * kGravity /
                                                  (4.0 * config.airframe.max_thrust_per_motor_n));
  return setpoint;
}

ExperimentResult runExperiment(const ExperimentSpec& spec) {
  ExperimentResult result;
  const config::Config config =
      spec.calibrate_accelerometer ? calibratedFor(spec.config, spec.scenario) : spec.config;
  std::vector<std::pair<double, ModeStep>> raw_modes;  // (time since start, step)
  double collision_event_s = -1.0;
  std::int64_t start_ns = 0;
  ClosedLoopSim* sim_ptr = nullptr;
  const auto observer = [&](const daemon::Record& r) {
    if (spec.on_record) {
      spec.on_record(r);
    }
    if (r.kind != daemon::Record::Kind::kEvent || sim_ptr == nullptr) {
      return;
    }
    const double t = static_cast<double>(r.event.time_ns - start_ns) * 1e-9;
    if (r.event.kind == daemon::EventKind::kModeChanged) {
      const plant::RigidBodyState& truth = sim_ptr->quadrotor().state();
      raw_modes.push_back({t, ModeStep{.time_s = 0.0,
                                       .to = r.event.mode_to,
                                       .cause = r.event.mode_cause,
                                       .guard_value = r.event.peak_m_s2,
                                       .truth = control::tiltCoordinates(truth.q_world_from_body,
                                                                         truth.rate_rad_s)}});
    } else if (r.event.kind == daemon::EventKind::kCollision && collision_event_s < 0.0) {
      collision_event_s = t;
    }
  };
  ClosedLoopSim sim(config, spec.scenario, observer, spec.hold_s, ClosedLoopSim::kDefaultStartNs,
                    spec.config_file);
  sim_ptr = &sim;
  start_ns = sim.nowNs();

  const daemon::Command setpoint = levelHoverSetpoint(spec.config, spec.setpoint_yaw_rad);

  const auto hold_steps = static_cast<std::int64_t>(spec.hold_s * 1000.0);
  const auto total_steps = hold_steps + static_cast<std::int64_t>(spec.after_s * 1000.0);
  bool arm_sent = false;
  double release_s = spec.hold_s;
  result.free_release = spec.scenario.walls.empty();
  bool measuring = false;  // since the impact, or since the release of a free release
  double impact_z = 0.0;
  double in_target_since_s = -1.0;
  bool wall_contact = false;
  for (std::int64_t k = 0; k < total_steps; ++k) {
    const double t = sim.elapsedS();
    if (!arm_sent && sim.core().imu().status == daemon::ImuStatus::kReady &&
        t > spec.hold_s - 0.3) {
      sim.command({.kind = daemon::CommandKind::kArm, .request_id = 1});
      arm_sent = true;
    }
    if (arm_sent && k % 20 == 0) {
      sim.command(setpoint);
    }
    sim.step();
    if (spec.on_step) {
      spec.on_step(sim.nowNs(), sim.quadrotor());
    }
    if (sim.elapsedS() <= release_s) {
      result.armed = sim.core().state() == daemon::VehicleState::kArmed;
      continue;
    }
    const plant::Quadrotor& quad = sim.quadrotor();
    const plant::RigidBodyState& s = quad.state();
    const double since_release = sim.elapsedS() - release_s;
    const bool ground = s.position_m.z() > -0.15;  // the frame's lowest point is ~5 cm down
    const bool touching_wall = quad.contactActive() && !ground;
    if (!measuring && (touching_wall || result.free_release)) {
      measuring = true;
      result.impact = touching_wall;
      result.impact_s = result.free_release ? 0.0 : since_release;
      impact_z = s.position_m.z();
    } else if (result.impact && touching_wall && !wall_contact) {
      ++result.wall_contacts;
    }
    wall_contact = touching_wall;
    if (!measuring) {
      continue;
    }
    const double tilt = tiltDeg(s.q_world_from_body);
    result.peak_tilt_deg = std::max(result.peak_tilt_deg, tilt);
    result.peak_rate_deg_s = std::max(result.peak_rate_deg_s, s.rate_rad_s.norm() * kRadToDeg);
    result.altitude_lost_m = std::max(result.altitude_lost_m, s.position_m.z() - impact_z);
    result.end_tilt_deg = tilt;
    result.end_rate_deg_s = s.rate_rad_s.head<2>().norm() * kRadToDeg;
    result.crashed = result.crashed || (ground && quad.contactActive());
    const bool in_target = tilt <= 3.0 && s.rate_rad_s.head<2>().norm() * kRadToDeg <= 15.0;
    const double since_impact = since_release - result.impact_s;
    if (result.time_to_target_s < 0.0) {
      if (in_target && in_target_since_s < 0.0) {
        in_target_since_s = since_impact;
      } else if (!in_target) {
        in_target_since_s = -1.0;
      }
      if (in_target_since_s >= 0.0 && since_impact - in_target_since_s >= 0.05) {
        result.time_to_target_s = in_target_since_s;
      }
    }
  }
  result.recovered = measuring && result.time_to_target_s >= 0.0 && !result.crashed;
  const double impact_abs_s = release_s + result.impact_s;
  if (collision_event_s >= 0.0 && result.impact) {
    result.detection_delay_s = collision_event_s - impact_abs_s;
  }
  for (const auto& [t, step] : raw_modes) {
    ModeStep shifted = step;
    shifted.time_s = t - impact_abs_s;
    result.modes.push_back(shifted);
  }
  return result;
}

}  // namespace qrecover::sim
