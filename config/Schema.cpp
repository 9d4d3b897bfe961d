// The schema table: every key of qrecoverd.toml, once. Validation (ConfigLoader), defaults()
// and the documentation (describeSchema(), exampleToml()) are all derived from it, so adding a
// key here is the whole change (plus the member in Config.hpp). Airframe defaults are the
// paper's vehicle (§5.1, reference sheet §1); the DroneCAN ranges are the specification's.
#include "config/Schema.hpp"

#include <algorithm>

namespace qrecover::config {

const std::vector<SectionSpec>& sections() {
  static const std::vector<SectionSpec> kSections = {
      {"airframe",
       "The vehicle, as the controller and the estimator model it. The defaults are the\n"
       "airframe of the paper (5-inch quad X, EMAX RS2306, 4S 2300 mAh).\n"
       "\n"
       "Motor numbering (PX4 quad X), seen from above, x forward, y right:\n"
       "\n"
       "                front (+x)\n"
       "    3 CW   \\              /   1 CCW\n"
       "             +----------+  --> right (+y)\n"
       "    2 CCW  /              \\   4 CW\n"
       "                  rear\n"
       "\n"
       "motor 1 front-right CCW, motor 2 rear-left CCW, motor 3 front-left CW,\n"
       "motor 4 rear-right CW; each on a 45-degree arm, arm_length_m from the centre of mass."},
      {"can", "The DroneCAN (UAVCAN v0) bus of the ESCs, on SocketCAN."},
      {"esc",
       "The four ESCs. Arrays are indexed by motor: motor 1 at index 0 (numbering: see\n"
       "[airframe])."},
      {"loop", "The hard-real-time control loop and its threads."},
      {"imu",
       "The ICM-42688-P inertial measurement unit on Linux spidev, its mounting and\n"
       "calibration."},
      {"estimator", "The attitude estimator (a quaternion complementary filter of Mahony type)."},
      {"control", "The attitude and rate controllers of normal flight (PX4-like)."},
      {"recovery",
       "The collision-recovery strategy of the paper: detection, the hybrid modes (COLLISION,\n"
       "IDLING, RECOVERY) and the recovery controller's gains and limits."},
      {"reachability",
       "The Hamilton-Jacobi guard of the IDLING to RECOVERY switch: the table qrecover-reach\n"
       "computes from this file (its [airframe], [esc], [control], [recovery] and this\n"
       "section) and how. The daemon refuses to start on a table computed for other values."},
      {"command", "The local control socket."},
      {"dds",
       "Telemetry over Cyclone DDS: topics rt/qrecover/state, state_lite, event, health and\n"
       "info (docs/TELEMETRY.md), published by the telemetry thread, never by the loop."},
  };
  return kSections;
}

const std::vector<KeySpec>& schema() {
  // section, name, unit, allowed, default, description, bound member
  static const std::vector<KeySpec> kSchema = {
      // [airframe]
      {"airframe", "mass_kg", "kg", FloatRange{0.05, 20.0}, floatValue(0.536),
       "Take-off mass including the battery.", bind<&Config::airframe, &Airframe::mass_kg>()},
      {"airframe", "inertia_kg_m2", "kg m^2", FloatRange{1e-6, 1.0},
       floatArray({2.4e-3, 2.4e-3, 3.8e-3}),
       "Diagonal of the body inertia about x, y, z (estimate: m l^2/12 diag(4.5, 4.5, 7)).",
       bind<&Config::airframe, &Airframe::inertia_kg_m2>()},
      {"airframe", "arm_length_m", "m", FloatRange{0.02, 1.0}, floatValue(0.11),
       "Distance from the centre of mass to a motor axis (not motor to motor).",
       bind<&Config::airframe, &Airframe::arm_length_m>()},
      {"airframe", "max_thrust_per_motor_n", "N", FloatRange{0.1, 200.0}, floatValue(16.95),
       "Static thrust of one motor at full throttle (1728 g).",
       bind<&Config::airframe, &Airframe::max_thrust_per_motor_n>()},
      {"airframe", "motor_time_constant_up_s", "s", FloatRange{0.001, 0.5}, floatValue(0.0125),
       "First-order time constant of a motor's thrust while it rises.",
       bind<&Config::airframe, &Airframe::motor_time_constant_up_s>()},
      {"airframe", "motor_time_constant_down_s", "s", FloatRange{0.001, 0.5}, floatValue(0.025),
       "First-order time constant of a motor's thrust while it falls.",
       bind<&Config::airframe, &Airframe::motor_time_constant_down_s>()},
      {"airframe", "yaw_torque_per_thrust_m", "m", FloatRange{0.0, 0.1}, floatValue(0.016),
       "Rotor drag torque about the motor axis per newton of thrust.",
       bind<&Config::airframe, &Airframe::yaw_torque_per_thrust_m>()},

      // [can]
      {"can", "interface", "", StringRule{1, 15}, stringValue("can0"),
       "SocketCAN interface of the ESC bus (IFNAMSIZ leaves 15 characters).",
       bind<&Config::can, &Can::interface>()},
      {"can", "node_id", "", IntegerRange{1, 125}, integerValue(10),
       "The daemon's own DroneCAN node id (126 and 127 are reserved for tools).",
       bind<&Config::can, &Can::node_id>()},
      {"can", "raw_command_priority", "", IntegerRange{0, 31}, integerValue(0),
       "DroneCAN priority of esc.RawCommand transfers (0 highest, 31 lowest).",
       bind<&Config::can, &Can::raw_command_priority>()},
      {"can", "arming_status_rate_hz", "Hz", IntegerRange{1, 50}, integerValue(2),
       "Rate of safety.ArmingStatus broadcasts (ESCs spin only while it says armed).",
       bind<&Config::can, &Can::arming_status_rate_hz>()},
      {"can", "node_status_rate_hz", "Hz", IntegerRange{1, 10}, integerValue(1),
       "Rate of the daemon's protocol.NodeStatus (peers call a node offline after 3 s).",
       bind<&Config::can, &Can::node_status_rate_hz>()},

      // [esc]
      {"esc", "node_ids", "", IntegerRange{1, 125}, integerArray({20, 21, 22, 23}),
       "DroneCAN node id of the ESC of motor 1..4; distinct, none equal to can.node_id.",
       bind<&Config::esc, &Esc::node_ids>()},
      {"esc", "esc_index", "", IntegerRange{0, 3}, integerArray({0, 1, 2, 3}),
       "RawCommand array slot of motor 1..4; a permutation of 0..3.",
       bind<&Config::esc, &Esc::esc_index>()},
      {"esc", "idle_throttle", "", FloatRange{0.0, 0.3}, floatValue(0.06),
       "Throttle while armed and idle, as a fraction of full scale.",
       bind<&Config::esc, &Esc::idle_throttle>()},
      {"esc", "status_timeout_ms", "ms", IntegerRange{10, 2000}, integerValue(100),
       "An esc.Status older than this makes that ESC stale.",
       bind<&Config::esc, &Esc::status_timeout_ms>()},

      // [loop]
      {"loop", "rate_hz", "Hz", IntegerRange{100, 8000}, integerValue(1000),
       "Rate of the control loop.", bind<&Config::loop, &Loop::rate_hz>()},
      {"loop", "priority", "", IntegerRange{1, 99}, integerValue(80),
       "SCHED_FIFO priority of the loop thread.", bind<&Config::loop, &Loop::priority>()},
      {"loop", "cpu", "", IntegerRange{-1, 1023}, integerValue(1),
       "CPU the loop thread is pinned to; -1 = no pinning.", bind<&Config::loop, &Loop::cpu>()},
      {"loop", "telemetry_cpu", "", IntegerRange{-1, 1023}, integerValue(0),
       "CPU the telemetry and logging thread is pinned to; -1 = no pinning.",
       bind<&Config::loop, &Loop::telemetry_cpu>()},
      {"loop", "allow_non_realtime", "", AnyBoolean{}, booleanValue(false),
       "Run without SCHED_FIFO if it cannot be had; for tests and the demo only.",
       bind<&Config::loop, &Loop::allow_non_realtime>()},
      {"loop", "ring_capacity", "records",
       IntegerRange{.min = 64, .max = 1048576, .power_of_two = true}, integerValue(4096),
       "Records buffered between the loop and the logging thread.",
       bind<&Config::loop, &Loop::ring_capacity>()},

      // [imu]
      {"imu", "spi_device", "",
       StringRule{.min_length = 2, .max_length = 4095, .absolute_path = true},
       stringValue("/dev/spidev0.0"), "spidev device node of the ICM-42688-P.",
       bind<&Config::imu, &Imu::spi_device>()},
      {"imu", "spi_speed_hz", "Hz", IntegerRange{100000, 24000000}, integerValue(10000000),
       "SPI clock (the ICM-42688-P allows up to 24 MHz).",
       bind<&Config::imu, &Imu::spi_speed_hz>()},
      {"imu", "spi_mode", "", IntegerSet{{0, 3}}, integerValue(0),
       "SPI mode (the ICM-42688-P supports modes 0 and 3).", bind<&Config::imu, &Imu::spi_mode>()},
      {"imu", "odr_hz", "Hz", IntegerSet{{1000, 2000, 4000, 8000}}, integerValue(1000),
       "Output data rate of the gyroscope and the accelerometer.",
       bind<&Config::imu, &Imu::odr_hz>()},
      {"imu", "rotation_deg", "deg", FloatRange{-180.0, 180.0}, floatArray({0.0, 0.0, 0.0}),
       "Sensor axes in the body frame: body_from_sensor = Rz(yaw) Ry(pitch) Rx(roll).",
       bind<&Config::imu, &Imu::rotation_deg>()},
      {"imu", "lever_arm_m", "m", FloatRange{-0.5, 0.5}, floatArray({0.0, 0.0, 0.0}),
       "Position of the sensor relative to the centre of mass, in the body frame (FRD).",
       bind<&Config::imu, &Imu::lever_arm_m>()},
      {"imu", "accel_offset_m_s2", "m/s^2", FloatRange{-5.0, 5.0}, floatArray({0.0, 0.0, 0.0}),
       "Accelerometer offset in the sensor's axes, subtracted before the scale (calibration).",
       bind<&Config::imu, &Imu::accel_offset_m_s2>()},
      {"imu", "accel_scale", "", FloatRange{0.8, 1.2}, floatArray({1.0, 1.0, 1.0}),
       "Accelerometer scale per sensor axis, applied after the offset (calibration).",
       bind<&Config::imu, &Imu::accel_scale>()},
      {"imu", "gyro_calibration_s", "s", FloatRange{0.2, 10.0}, floatValue(1.0),
       "Time at rest over which the gyro bias is measured before the first arming.",
       bind<&Config::imu, &Imu::gyro_calibration_s>()},

      // [estimator]
      {"estimator", "kp", "1/s", FloatRange{0.0, 20.0}, floatValue(1.0),
       "Proportional gain of the attitude filter's accelerometer correction.",
       bind<&Config::estimator, &Estimator::kp>()},
      {"estimator", "ki", "1/s^2", FloatRange{0.0, 5.0}, floatValue(0.05),
       "Integral gain of the gyro bias estimate.", bind<&Config::estimator, &Estimator::ki>()},
      {"estimator", "accel_gate_g", "g", FloatRange{0.01, 0.5}, floatValue(0.1),
       "Accelerometer used only within this of 1 g, unclipped and with no collision flagged.",
       bind<&Config::estimator, &Estimator::accel_gate_g>()},
      {"estimator", "accel_max_rate_deg_s", "deg/s", FloatRange{5.0, 2000.0}, floatValue(60.0),
       "Accelerometer used only while the body turns slower than this (a tumble reads thrust).",
       bind<&Config::estimator, &Estimator::accel_max_rate_deg_s>()},
      {"estimator", "boost_kp", "1/s", FloatRange{0.0, 50.0}, floatValue(10.0),
       "Proportional gain after a clipped gyro or a gap in the samples (and, without the drag "
       "model, after a long accelerometer outage), to re-converge fast.",
       bind<&Config::estimator, &Estimator::boost_kp>()},
      {"estimator", "boost_duration_s", "s", FloatRange{0.0, 5.0}, floatValue(0.5),
       "How long the boosted gain lasts once the accelerometer is accepted again.",
       bind<&Config::estimator, &Estimator::boost_duration_s>()},
      {"estimator", "drag_linear", "1/s", FloatRange{0.0, 2.0}, floatValue(0.23),
       "Linear drag per unit mass at hover, rotors' 0.20 and body's 0.04 (docs/VEHICLE.md): in "
       "flight the tilt is corrected from the velocity it measures, true under a sustained "
       "acceleration. 0: from the direction of f only.",
       bind<&Config::estimator, &Estimator::drag_linear>()},
      {"estimator", "drag_quadratic", "1/m", FloatRange{0.0, 1.0}, floatValue(0.019),
       "Quadratic body drag per unit mass (0.01 N/(m/s)^2 on 0.536 kg), as PX4's EKF2_BCOEF.",
       bind<&Config::estimator, &Estimator::drag_quadratic>()},
      {"estimator", "drag_bandwidth", "rad/s", FloatRange{0.05, 5.0}, floatValue(0.5),
       "Bandwidth of the drag-aided tilt loop: higher settles faster, passes more vibration; 0.5 "
       "settles in about 5 s.",
       bind<&Config::estimator, &Estimator::drag_bandwidth>()},

      // [control]
      {"control", "attitude_gain", "1/s", FloatRange{0.1, 50.0}, floatArray({6.5, 6.5, 2.8}),
       "Attitude gain k of roll, pitch, yaw: the inverse of the attitude time constant.",
       bind<&Config::control, &Control::attitude_gain>()},
      {"control", "rate_gain", "1/s", FloatRange{0.1, 200.0}, floatArray({20.0, 20.0, 10.0}),
       "Rate gain k_r of eq. 17 for roll, pitch, yaw.",
       bind<&Config::control, &Control::rate_gain>()},
      {"control", "rate_limit_deg_s", "deg/s", FloatRange{10.0, 2000.0},
       floatArray({220.0, 220.0, 200.0}), "Body-rate limits of normal flight (PX4: 220 deg/s).",
       bind<&Config::control, &Control::rate_limit_deg_s>()},
      {"control", "yaw_weight", "", FloatRange{0.0, 1.0}, floatValue(0.4),
       "Share of the yaw error corrected together with the tilt (tilt first; PX4: 0.4).",
       bind<&Config::control, &Control::yaw_weight>()},
      {"control", "rate_integral_gain", "1/s^2", FloatRange{0.0, 500.0},
       floatArray({27.0, 27.0, 5.0}),
       "Rate integral k_i: holds level with a weak motor or the CG off; PX4's I/P ratio on "
       "rate_gain.",
       bind<&Config::control, &Control::rate_integral_gain>()},
      {"control", "rate_integral_limit_n_m", "N m", FloatRange{0.0, 1.0},
       floatArray({0.1, 0.1, 0.02}),
       "Largest integral torque: a motor at 75 % with the CG 1 cm off needs 0.08 N m roll.",
       bind<&Config::control, &Control::rate_integral_limit_n_m>()},
      {"control", "hover_thrust_min_ratio", "", FloatRange{0.3, 1.0}, floatValue(0.6),
       "Learnt hover thrust at least this share of mass x g (a lighter vehicle, stronger motors).",
       bind<&Config::control, &Control::hover_thrust_min_ratio>()},
      {"control", "hover_thrust_max_ratio", "", FloatRange{1.0, 3.0}, floatValue(1.6),
       "Learnt hover thrust at most this share of mass x g: a payload, a weak motor, a sag.",
       bind<&Config::control, &Control::hover_thrust_max_ratio>()},
      {"control", "hover_thrust_drift", "1/sqrt(s)", FloatRange{0.0, 0.2}, floatValue(0.03),
       "Kalman process noise of the hover thrust: learns in 0.05 s, so a hit's sink stays small.",
       bind<&Config::control, &Control::hover_thrust_drift>()},

      // [recovery]
      {"recovery", "enabled", "", AnyBoolean{}, booleanValue(true),
       "Collision recovery on; false is the baseline: normal flight only, PX4-like limits.",
       bind<&Config::recovery, &Recovery::enabled>()},
      {"recovery", "collision_threshold_g", "g", FloatRange{0.3, 10.0}, floatValue(1.0),
       "Horizontal world acceleration residual that is a collision (paper eq. 12: 1 g).",
       bind<&Config::recovery, &Recovery::collision_threshold_g>()},
      {"recovery", "strong_delta_v_m_s", "m/s", FloatRange{0.05, 10.0}, floatValue(1.0),
       "Velocity change of an impact above which the vehicle goes through IDLING.",
       bind<&Config::recovery, &Recovery::strong_delta_v_m_s>()},
      {"recovery", "detector_hold_s", "s", FloatRange{0.005, 1.0}, floatValue(0.05),
       "Time below the threshold before the detector re-arms: one impact is one event.",
       bind<&Config::recovery, &Recovery::detector_hold_s>()},
      {"recovery", "collision_max_s", "s", FloatRange{0.005, 1.0}, floatValue(0.05),
       "Longest COLLISION mode, even while contact goes on.",
       bind<&Config::recovery, &Recovery::collision_max_s>()},
      {"recovery", "idling_timeout_s", "s", FloatRange{0.0, 2.0}, floatValue(0.15),
       "Longest IDLING mode if the reachability guard never holds.",
       bind<&Config::recovery, &Recovery::idling_timeout_s>()},
      {"recovery", "idling_throttle", "", FloatRange{0.0, 0.3}, floatValue(0.08),
       "Throttle of every motor in IDLING, as a fraction of full scale.",
       bind<&Config::recovery, &Recovery::idling_throttle>()},
      {"recovery", "target_tilt_deg", "deg", FloatRange{0.5, 30.0}, floatValue(3.0),
       "Recovery target set: tilt within this on each axis (paper: 3 deg).",
       bind<&Config::recovery, &Recovery::target_tilt_deg>()},
      {"recovery", "target_rate_deg_s", "deg/s", FloatRange{1.0, 200.0}, floatValue(15.0),
       "Recovery target set: roll and pitch rates within this (paper: 15 deg/s).",
       bind<&Config::recovery, &Recovery::target_rate_deg_s>()},
      {"recovery", "target_dwell_s", "s", FloatRange{0.0, 1.0}, floatValue(0.05),
       "Time inside the target set before RECOVERY ends.",
       bind<&Config::recovery, &Recovery::target_dwell_s>()},
      {"recovery", "max_descent_m_s", "m/s", FloatRange{0.05, 10.0}, floatValue(0.5),
       "RECOVERY ends only once the vehicle falls slower than this (level is not enough).",
       bind<&Config::recovery, &Recovery::max_descent_m_s>()},
      {"recovery", "descent_gain", "1/s", FloatRange{0.0, 20.0}, floatValue(8.0),
       "RECOVERY adds m x this x the descent speed to the hover thrust, to stop the fall.",
       bind<&Config::recovery, &Recovery::descent_gain>()},
      {"recovery", "attitude_gain", "1/s", FloatRange{0.1, 50.0}, floatValue(16.0),
       "Attitude gain k of roll and pitch while recovering (16 with rate_gain 40: a flip from "
       "180 deg in 0.26 s, k/k_r = 0.4 as with 8 and 20).",
       bind<&Config::recovery, &Recovery::attitude_gain>()},
      {"recovery", "rate_limit_deg_s", "deg/s", FloatRange{10.0, 2000.0}, floatValue(1000.0),
       "Roll and pitch rate limit while recovering (above normal flight's).",
       bind<&Config::recovery, &Recovery::rate_limit_deg_s>()},
      {"recovery", "no_rotation_rate_deg_s", "deg/s", FloatRange{5.0, 500.0}, floatValue(60.0),
       "A collision whose roll and pitch rates stay below this keeps the motors' thrust and "
       "skips IDLING: a hit at the CG's height pushes without turning, and a cut only drops the "
       "vehicle (60: 4x the target set's 15 deg/s, below a 0.5 m/s hit's 200 deg/s).",
       bind<&Config::recovery, &Recovery::no_rotation_rate_deg_s>()},
      {"recovery", "rate_gain", "1/s", FloatRange{0.1, 200.0}, floatValue(40.0),
       "Rate gain k_r of roll and pitch while recovering (40: k_r x 25 ms motor lag = 1, damping "
       "0.5; the rate error must fall from 1000 to 15 deg/s within a 0.3 s flip).",
       bind<&Config::recovery, &Recovery::rate_gain>()},
      {"recovery", "pinned_tilt_deg", "deg", FloatRange{10.0, 90.0}, floatValue(25.0),
       "Pinned to the wall: in RECOVERY and in contact, the thrust axis leans at least this far "
       "toward the contact (against the residual's push) ...",
       bind<&Config::recovery, &Recovery::pinned_tilt_deg>()},
      {"recovery", "pinned_rate_deg_s", "deg/s", FloatRange{1.0, 500.0}, floatValue(30.0),
       "... with roll and pitch rates below this (twice the target set's) ...",
       bind<&Config::recovery, &Recovery::pinned_rate_deg_s>()},
      {"recovery", "pinned_dwell_s", "s", FloatRange{0.02, 2.0}, floatValue(0.2),
       "... for this long: then one motor levers the vehicle off the wall (docs/REACHABILITY.md, "
       "the lever).",
       bind<&Config::recovery, &Recovery::pinned_dwell_s>()},
      {"recovery", "pinned_release_tilt_deg", "deg", FloatRange{0.0, 90.0}, floatValue(20.0),
       "The lever ends once the thrust axis leans toward the wall by less than this; RECOVERY's "
       "controller levels from there (released at 30 deg or more, vehicles went back to the wall).",
       bind<&Config::recovery, &Recovery::pinned_release_tilt_deg>()},
      {"recovery", "pinned_lever_max_s", "s", FloatRange{0.05, 5.0}, floatValue(1.0),
       "Longest lever; RECOVERY's controller takes over after it.",
       bind<&Config::recovery, &Recovery::pinned_lever_max_s>()},

      // [reachability]
      {"reachability", "guard_table", "", StringRule{1, 255}, stringValue("guard_recovery.qrt"),
       "Guard table file; a relative path is looked up in the folder of this file.",
       bind<&Config::reachability, &Reachability::guard_table>()},
      {"reachability", "horizon_s", "s", FloatRange{0.1, 3.0}, floatValue(1.0),
       "Recovery capture set: states that reach the recovery target set within this.",
       bind<&Config::reachability, &Reachability::horizon_s>()},
      {"reachability", "tilt_nodes", "", IntegerRange{36, 720}, integerValue(180),
       "Grid nodes over the full turn of tilt (periodic, -180 to 180 deg).",
       bind<&Config::reachability, &Reachability::tilt_nodes>()},
      {"reachability", "rate_nodes", "", IntegerRange{21, 1001}, integerValue(481),
       "Grid nodes of the body-rate axis, from -rate_max_deg_s to rate_max_deg_s.",
       bind<&Config::reachability, &Reachability::rate_nodes>()},
      {"reachability", "rate_max_deg_s", "deg/s", FloatRange{100.0, 3000.0}, floatValue(2000.0),
       "Edge of the grid's rate axis (4 m/s hits reach 1879 deg/s); beyond it IDLING ends at once.",
       bind<&Config::reachability, &Reachability::rate_max_deg_s>()},
      {"reachability", "torque_error", "", FloatRange{0.0, 0.9}, floatValue(0.3),
       "Disturbance: relative error of the delivered torque (thrust map, inertia, motor lag).",
       bind<&Config::reachability, &Reachability::torque_error>()},
      {"reachability", "disturbance_torque_n_m", "N m", FloatRange{0.0, 1.0}, floatValue(0.005),
       "Disturbance: torque bound on top (centre-of-mass offset, rotor mismatch, drag).",
       bind<&Config::reachability, &Reachability::disturbance_torque_n_m>()},

      // [command]
      {"command", "socket_path", "",
       StringRule{.min_length = 2, .max_length = 107, .absolute_path = true},
       stringValue("/run/qrecoverd/control.sock"),
       "Unix socket of the control interface (sun_path leaves 107 characters).",
       bind<&Config::command, &Command::socket_path>()},
      {"command", "group", "", StringRule{1, 32}, stringValue("qrecover"),
       "Group allowed to connect to the control socket.",
       bind<&Config::command, &Command::group>()},
      {"command", "setpoint_timeout_ms", "ms", IntegerRange{20, 5000}, integerValue(200),
       "A setpoint older than this counts as lost.",
       bind<&Config::command, &Command::setpoint_timeout_ms>()},

      // [dds]
      {"dds", "enabled", "", AnyBoolean{}, booleanValue(true),
       "Publish telemetry over DDS; false: no DDS participant at all.",
       bind<&Config::dds, &Dds::enabled>()},
      {"dds", "domain_id", "", IntegerRange{0, 232}, integerValue(0),
       "DDS domain id (ROS_DOMAIN_ID's meaning; 232 is the largest RTPS allows on UDP).",
       bind<&Config::dds, &Dds::domain_id>()},
      {"dds", "interface", "", StringRule{0, 15}, stringValue("lo"),
       "Network interface of DDS; \"lo\" keeps it on this host; empty: CYCLONEDDS_URI decides.",
       bind<&Config::dds, &Dds::interface>()},
      {"dds", "state_batch", "cycles", IntegerRange{1, 50}, integerValue(10),
       "Loop cycles per rt/qrecover/state sample (10 at 1 kHz: 100 samples/s).",
       bind<&Config::dds, &Dds::state_batch>()},
      {"dds", "lite_rate_hz", "Hz", IntegerRange{1, 200}, integerValue(50),
       "Rate of rt/qrecover/state_lite, one cycle per sample (dashboards over Wi-Fi).",
       bind<&Config::dds, &Dds::lite_rate_hz>()},
      {"dds", "health_rate_hz", "Hz", IntegerRange{1, 50}, integerValue(10),
       "Rate of rt/qrecover/health (loop timing, fault and loss counters).",
       bind<&Config::dds, &Dds::health_rate_hz>()},
      {"dds", "event_history", "events", IntegerRange{16, 65536}, integerValue(4096),
       "Events the publisher keeps for readers that join late (transient-local depth).",
       bind<&Config::dds, &Dds::event_history>()},
  };
  return kSchema;
}

std::string KeySpec::dottedKey() const {
  return std::string(section) + "." + std::string(name);
}

const KeySpec* findKey(std::string_view section, std::string_view name) {
  const auto& keys = schema();
  const auto it = std::find_if(keys.begin(), keys.end(), [&](const KeySpec& spec) {
    return spec.section == section && spec.name == name;
  });
  return it == keys.end() ? nullptr : &*it;
}

const SectionSpec* findSection(std::string_view name) {
  const auto& all = sections();
  const auto it =
      std::find_if(all.begin(), all.end(), [&](const SectionSpec& s) { return s.name == name; });
  return it == all.end() ? nullptr : &*it;
}

std::string describeType(const KeySpec& spec) {
  const std::string scalar(typeName(spec.type()));
  if (!spec.isArray()) {
    return scalar;
  }
  return "array of " + std::to_string(spec.arrayLength()) + " " + scalar + "s";
}

std::string describeAllowedScalar(const KeySpec& spec) {
  // Appended piece by piece: GCC 12 at -O3 sees a false overlap (-Wrestrict) in the
  // operator+ chain.
  std::string text = describeAllowed(spec.allowed);
  if (!spec.unit.empty()) {
    text.append(" ").append(spec.unit);
  }
  text.append(" (").append(typeName(spec.type())).append(")");
  return text;
}

std::string describeAllowedFull(const KeySpec& spec) {
  if (spec.isArray()) {
    return "an array of " + std::to_string(spec.arrayLength()) + ", each " +
           describeAllowedScalar(spec);
  }
  return describeAllowedScalar(spec);
}

}  // namespace qrecover::config
