#pragma once
// One collision experiment as the paper flies it (§5), in process on ClosedLoopSim: the vehicle is
// held still where the scenario starts while qrecoverd's loop core comes up (IMU bring-up, gyro
// bias at rest), is armed and streams a level setpoint at hover thrust (qrecoverctl's stream, at
// 50 Hz); then it is released with the scenario's velocity toward the wall and flies until the
// end. What happens is measured on the plant's truth and the loop's records: the impact, the mode
// sequence, the time from the impact to the recovery target set, the peak tilt and rate, the
// altitude lost, a crash (the ground touched). A scenario without walls is a free release (an
// attitude and a rate at altitude, e.g. released inverted): its figures count from the release.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "config/Config.hpp"
#include "config/ShippedConfigFile.hpp"
#include "control/FlightModes.hpp"
#include "records/Command.hpp"
#include "records/Records.hpp"
#include "tools/plant/Quadrotor.hpp"
#include "tools/plant/Scenario.hpp"

namespace qrecover::sim {

struct ExperimentSpec {
  config::Config config;
  /// The file `config` came from: its folder holds a relative guard table.
  std::filesystem::path config_file = config::shippedConfigFile();
  plant::Scenario scenario;
  double hold_s = 1.5;   ///< held still before the release [s]: > the gyro calibration
  double after_s = 3.0;  ///< flown after the release [s]
  /// The setpoint's heading [rad] in the estimator's yaw frame, whose origin is the heading the
  /// vehicle had when the estimator started (no magnetometer: docs/VEHICLE.md, "The yaw frame"):
  /// 0 holds the heading it was released with, whatever the scenario's true yaw.
  double setpoint_yaw_rad = 0.0;
  /// The config's accelerometer calibration set to the scenario's sensor errors, as a bench
  /// calibration would leave it (an uncalibrated 20 mg bias tilts level flight by 1.1 deg and, with
  /// no position control, flies the vehicle back into the wall).
  bool calibrate_accelerometer = true;
  /// Every record the loop core publishes, in order (qrecover-sim --record); may be empty.
  std::function<void(const daemon::Record&)> on_record;
  /// The plant after every loop period, at the loop's clock [ns] (qrecover-sim --truth); may be
  /// empty.
  std::function<void(std::int64_t time_ns, const plant::Quadrotor&)> on_step;
};

struct ModeStep {
  double time_s = 0.0;  ///< since the impact (negative: before it) [s]
  control::FlightMode to = control::FlightMode::kNormal;
  control::ModeCause cause = control::ModeCause::kNone;
  /// The guard's value the loop saw at an IDLING -> RECOVERY transition (<= 0: inside), else 0.
  double guard_value = 0.0;
  /// The plant's true state at the transition, in the guard's tilt coordinates.
  control::GuardState truth{};
};

struct ExperimentResult {
  bool armed = false;  ///< the loop armed before the release
  /// No wall in the scene: every figure below that counts from the impact counts from the
  /// release instead (impact stays false, impact_s 0).
  bool free_release = false;
  bool impact = false;            ///< the vehicle touched the wall
  double impact_s = 0.0;          ///< time of the first wall contact since the release [s]
  double detection_delay_s = -1;  ///< impact to the detector's collision event [s], -1: none
  /// Back in the target set (tilt <= 3 deg, roll/pitch rates <= 15 deg/s on the truth, for
  /// 50 ms) without touching the ground; the time from the impact (free release: from the
  /// release) to its entry [s].
  bool recovered = false;
  double time_to_target_s = -1.0;
  int wall_contacts = 0;             ///< contact episodes with the wall after the first
  double peak_tilt_deg = 0.0;        ///< after the impact, truth
  double peak_rate_deg_s = 0.0;      ///< |omega| after the impact, truth
  double end_tilt_deg = 0.0;         ///< at the end of the run, truth
  double end_rate_deg_s = 0.0;       ///< roll/pitch rate at the end of the run, truth
  double altitude_lost_m = 0.0;      ///< the lowest point after the impact below the impact's
  bool crashed = false;              ///< the ground touched
  std::vector<ModeStep> modes;       ///< the recovery automaton's transitions
  std::string modeSequence() const;  ///< e.g. "NORMAL>COLLISION>IDLING>RECOVERY>NORMAL"
};

ExperimentResult runExperiment(const ExperimentSpec& spec);

/// The config's accelerometer calibration set to the scenario's sensor errors, as a bench
/// calibration would leave it (what ExperimentSpec::calibrate_accelerometer does).
config::Config calibratedFor(config::Config config, const plant::Scenario& scenario);

/// The setpoint qrecoverctl would stream for these flights: level at heading yaw_rad, the
/// collective that holds the airframe's mass up.
daemon::Command levelHoverSetpoint(const config::Config& config, double yaw_rad);

/// The angle between the body's z axis and the world's down [deg], in [0, 180].
double tiltDeg(const Eigen::Quaterniond& q_world_from_body);

}  // namespace qrecover::sim
