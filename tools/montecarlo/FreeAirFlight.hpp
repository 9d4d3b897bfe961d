#pragma once
// A no-collision run for the detector's false-alarm rate: the experiment's flight (held still
// while the daemon comes up and arms, a level setpoint at hover thrust streamed at 50 Hz, then
// released) in a scenario with nothing to hit, on ClosedLoopSim (the loop core itself). Every
// kCollision event the loop publishes while the plant has had no contact for `clear_s` is a
// false alarm. Experiment (tools/sim) measures only from the first wall contact, so this flight
// keeps its own loop; the arming and the setpoint stream are the experiment's.
#include "config/Config.hpp"
#include "tools/plant/Scenario.hpp"
#include "tools/sim/Experiment.hpp"

namespace qrecover::montecarlo {

struct FreeAirSpec {
  config::Config config;
  plant::Scenario scenario;
  double hold_s = 1.5;   ///< held still before the release [s], > the gyro calibration
  double after_s = 3.0;  ///< flown after the release [s]
  double clear_s = 0.1;  ///< a collision event this soon after a contact is not false [s]
};

struct FreeAirResult {
  bool armed = false;               ///< the loop armed before the release
  int collision_events = 0;         ///< kCollision events after the release
  int false_alarms = 0;             ///< of them, with no plant contact within clear_s
  bool contact = false;             ///< the plant touched something (no scene: never)
  double peak_residual_m_s2 = 0.0;  ///< the detector's horizontal residual, max after release
  double peak_rate_deg_s = 0.0;     ///< |omega| after the release, truth
  double peak_tilt_deg = 0.0;       ///< after the release, truth
  bool operator==(const FreeAirResult&) const = default;
};

FreeAirResult runFreeAir(const FreeAirSpec& spec);

using sim::calibratedFor;

}  // namespace qrecover::montecarlo
