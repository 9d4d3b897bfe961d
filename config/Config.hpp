// The typed configuration of qrecoverd, one plain struct per section of qrecoverd.toml.
//
// The members carry no default initialisers on purpose: every default, range and description
// lives once in the schema table (config/Schema.cpp), and defaults() applies it. A
// value-initialised Config{} is all zeros and is not a valid configuration.
//
// Motor numbering (PX4 quad X), seen from above, x forward, y right (body FRD):
//
//                 front (+x)
//     3 CW   \              /   1 CCW
//              +----------+  --> right (+y)
//     2 CCW  /              \   4 CW
//                   rear
//
// motor 1 front-right CCW, motor 2 rear-left CCW, motor 3 front-left CW, motor 4 rear-right CW.
// Each motor sits on a 45-degree arm at arm_length_m from the centre of mass. Arrays indexed by
// motor (esc.node_ids, esc.esc_index) hold motor 1 at index 0.
#pragma once

#include <array>
#include <cstddef>
#include <string>

namespace qrecover::config {

// The vehicle, as the controller and the estimator model it.
struct Airframe {
  double mass_kg;
  std::array<double, 3> inertia_kg_m2;  // diagonal of the body inertia: xx, yy, zz
  double arm_length_m;                  // centre of mass to motor axis
  double max_thrust_per_motor_n;
  double motor_time_constant_up_s;    // first-order lag while thrust rises
  double motor_time_constant_down_s;  // first-order lag while thrust falls
  double yaw_torque_per_thrust_m;     // rotor drag torque per newton of thrust

  bool operator==(const Airframe&) const = default;
};

// The DroneCAN bus and the daemon's own node on it.
struct Can {
  std::string interface;  // SocketCAN interface name, e.g. "can0"
  int node_id;            // the daemon's own DroneCAN node id
  int raw_command_priority;
  int arming_status_rate_hz;
  int node_status_rate_hz;

  bool operator==(const Can&) const = default;
};

// The four ESCs, indexed by motor number - 1.
struct Esc {
  std::array<int, 4> node_ids;   // DroneCAN node id of the ESC of motor 1..4
  std::array<int, 4> esc_index;  // RawCommand array slot of motor 1..4
  double idle_throttle;          // fraction of full-scale throttle while armed and idle
  int status_timeout_ms;         // an esc.Status older than this makes that ESC stale

  bool operator==(const Esc&) const = default;
};

// The real-time control loop and its threads.
struct Loop {
  int rate_hz;
  int priority;               // SCHED_FIFO priority of the loop thread
  int cpu;                    // CPU the loop thread is pinned to, -1 = no pinning
  int telemetry_cpu;          // CPU the telemetry/logging thread is pinned to, -1 = no pinning
  bool allow_non_realtime;    // run without SCHED_FIFO (tests and the demo only)
  std::size_t ring_capacity;  // records between the loop and the logging thread, power of two

  bool operator==(const Loop&) const = default;
};

// The ICM-42688-P on spidev.
struct Imu {
  std::string spi_device;
  int spi_speed_hz;
  int spi_mode;                             // SPI mode 0 or 3
  int odr_hz;                               // output data rate of gyro and accelerometer
  std::array<double, 3> rotation_deg;       // sensor axes in the body: roll, pitch, yaw
  std::array<double, 3> lever_arm_m;        // sensor position from the centre of mass, body
  std::array<double, 3> accel_offset_m_s2;  // sensor axes
  std::array<double, 3> accel_scale;        // sensor axes
  double gyro_calibration_s;                // at rest, before the first arming

  bool operator==(const Imu&) const = default;
};

// The attitude estimator.
struct Estimator {
  double kp;                    // [1/s]
  double ki;                    // [1/s^2]
  double accel_gate_g;          // [g]
  double accel_max_rate_deg_s;  // [deg/s]
  double boost_kp;              // [1/s]
  double boost_duration_s;      // [s]
  double drag_linear;           // [1/s] 0: no drag model
  double drag_quadratic;        // [1/m]
  double drag_bandwidth;        // [rad/s]

  bool operator==(const Estimator&) const = default;
};

// The controllers of normal flight.
struct Control {
  std::array<double, 3> attitude_gain;     // [1/s] roll, pitch, yaw
  std::array<double, 3> rate_gain;         // [1/s]
  std::array<double, 3> rate_limit_deg_s;  // [deg/s]
  double yaw_weight;                       // [0, 1]
  // The rate integral and the learnt hover thrust (docs/VEHICLE.md).
  std::array<double, 3> rate_integral_gain;       // [1/s^2]
  std::array<double, 3> rate_integral_limit_n_m;  // [N m]
  double hover_thrust_min_ratio;                  // of mass x g
  double hover_thrust_max_ratio;                  // of mass x g
  double hover_thrust_drift;                      // [1/sqrt(s)]

  bool operator==(const Control&) const = default;
};

// The collision-recovery strategy.
struct Recovery {
  bool enabled;                  // false: the baseline, normal flight only
  double collision_threshold_g;  // [g]
  double strong_delta_v_m_s;     // [m/s]
  double detector_hold_s;        // [s]
  double collision_max_s;        // [s]
  double idling_timeout_s;       // [s]
  double idling_throttle;        // fraction of full scale
  double target_tilt_deg;        // [deg]
  double target_rate_deg_s;      // [deg/s]
  double target_dwell_s;         // [s]
  double max_descent_m_s;        // [m/s]
  double descent_gain;           // [1/s]
  double attitude_gain;          // [1/s] roll and pitch
  double rate_limit_deg_s;       // [deg/s] roll and pitch
  // [deg/s] a collision whose roll and pitch rates stay below this keeps the thrust
  double no_rotation_rate_deg_s;
  // [1/s] roll and pitch rate gain while recovering
  double rate_gain;
  // pinned to the wall: the thrust's lean toward the contact [deg], the rates below [deg/s], for
  // [s]; the lever's release lean [deg] and its longest duration [s]
  double pinned_tilt_deg;
  double pinned_rate_deg_s;
  double pinned_dwell_s;
  double pinned_release_tilt_deg;
  double pinned_lever_max_s;

  bool operator==(const Recovery&) const = default;
};

// The reachability guard of the IDLING to RECOVERY switch and how its table is computed.
struct Reachability {
  std::string guard_table;        // table file; relative: next to the config, then shipped
  double horizon_s;               // [s] capture within this
  int tilt_nodes;                 // grid nodes over the full turn of tilt
  int rate_nodes;                 // grid nodes of the rate axis
  double rate_max_deg_s;          // [deg/s] rate axis from -this to this
  double torque_error;            // relative torque error in the disturbance
  double disturbance_torque_n_m;  // [N m] torque disturbance on top

  bool operator==(const Reachability&) const = default;
};

// The local control socket.
struct Command {
  std::string socket_path;
  std::string group;        // the group allowed to use the socket
  int setpoint_timeout_ms;  // a setpoint older than this is discarded

  bool operator==(const Command&) const = default;
};

// Telemetry over Cyclone DDS (docs/TELEMETRY.md).
struct Dds {
  bool enabled;
  int domain_id;
  std::string interface;  // "lo": this host only; empty: CYCLONEDDS_URI decides
  int state_batch;        // cycles per rt/qrecover/state sample
  int lite_rate_hz;
  int health_rate_hz;
  int event_history;  // events kept for late joiners

  bool operator==(const Dds&) const = default;
};

struct Config {
  Airframe airframe;
  Can can;
  Esc esc;
  Loop loop;
  Imu imu;
  Estimator estimator;
  Control control;
  Recovery recovery;
  Reachability reachability;
  Command command;
  Dds dds;

  bool operator==(const Config&) const = default;
};

// The configuration with every key at its documented default (from the schema table).
Config defaults();

}  // namespace qrecover::config
