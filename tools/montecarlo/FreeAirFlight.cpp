#include "tools/montecarlo/FreeAirFlight.hpp"

#include <algorithm>
#include <cmath>

#include "tools/sim/ClosedLoopSim.hpp"

namespace qrecover::montecarlo {
using sim::tiltDeg;

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

}  // namespace

FreeAirResult runFreeAir(const FreeAirSpec& spec) {
  FreeAirResult result;
  const config::Config config = calibratedFor(spec.config, spec.scenario);
  bool released = false;
  double last_contact_s = -1e9;
  sim::ClosedLoopSim* sim_ptr = nullptr;
  const auto observer = [&](const daemon::Record& r) {
    if (!released || sim_ptr == nullptr) {
      return;
    }
    if (r.kind == daemon::Record::Kind::kCycle) {
      result.peak_residual_m_s2 = std::max(result.peak_residual_m_s2,
                                           static_cast<double>(r.cycle.horizontal_residual_m_s2));
    } else if (r.event.kind == daemon::EventKind::kCollision) {
      ++result.collision_events;
      // The plant has advanced to this cycle's time before the loop core steps.
      const bool touching = sim_ptr->quadrotor().contactActive();
      if (!touching && sim_ptr->elapsedS() - last_contact_s > spec.clear_s) {
        ++result.false_alarms;
      }
    }
  };
  sim::ClosedLoopSim sim(config, spec.scenario, observer, spec.hold_s);
  sim_ptr = &sim;

  // As in sim::runExperiment: level at the scenario's heading, hover thrust.
  const daemon::Command setpoint =
      sim::levelHoverSetpoint(spec.config, spec.scenario.attitude_rad.z());

  const auto hold_steps = static_cast<std::int64_t>(spec.hold_s * 1000.0);
  const auto total_steps = hold_steps + static_cast<std::int64_t>(spec.after_s * 1000.0);
  bool arm_sent = false;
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
    // From the step that ends past the hold on (the plant is released within it), as the
    // experiment measures.
    released = k + 1 > hold_steps;
    sim.step();
    if (!released) {
      result.armed = sim.core().state() == daemon::VehicleState::kArmed;
      continue;
    }
    const plant::Quadrotor& quad = sim.quadrotor();
    if (quad.contactActive()) {
      result.contact = true;
      last_contact_s = sim.elapsedS();
    }
    const plant::RigidBodyState& s = quad.state();
    result.peak_rate_deg_s = std::max(result.peak_rate_deg_s, s.rate_rad_s.norm() * kRadToDeg);
    result.peak_tilt_deg = std::max(result.peak_tilt_deg, tiltDeg(s.q_world_from_body));
  }
  return result;
}

}  // namespace qrecover::montecarlo
