#include "daemon/core/LoopCore.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "can/dronecan/RawCommand.hpp"
#include "control/from_config/ControllerFromConfig.hpp"

namespace qrecover::daemon {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kNsPerMs = 1'000'000;
constexpr double kStandardGravityM_s2 = 9.80665;
// NORMAL's descent arrest after a recovery ends once the integrated vertical speed has stayed
// below kDescentSettledM_s for kDescentSettleS, or after kDescentArrestMaxS (the IMU-integrated
// speed drifts with the accelerometer's bias and the tilt error: 0.05 m/s^2 is 0.15 m/s in 3 s).
constexpr double kDescentSettledM_s = 0.03;
constexpr double kDescentSettleS = 0.3;
constexpr double kDescentArrestMaxS = 3.0;
// In NORMAL the vertical speed is integrated with this leak [s], so that a hit finds the speed the
// vehicle had in the last second before it (the fall the detection's first samples did not see, a
// heavier vehicle's sag after a release) and the arrest stops the whole fall; the leak bounds the
// accelerometer bias's share to bias x 1 s, as a steady climb or descent is the stream's business.
constexpr double kNormalSpeedLeakS = 1.0;
// RECOVERY learns the rate integral only after this long [s] (the flip's 0.3 s bound): before it
// the errors are the righting's transient; a recovery still short of the target set after it is
// held off by a steady torque (a weak motor NORMAL had no time to learn, a chipped propeller).
constexpr double kRecoveryLearnsAfterS = 0.3;
// The hover thrust learns only within this tilt error of the setpoint [rad] (15 deg).
constexpr double kHoverLearnMaxTiltErrorRad = 15.0 * 3.14159265358979323846 / 180.0;
// ... and, after a manoeuvre beyond that, once the vertical speed integrated since is below this
// [m/s] (drag along the thrust axis: 0.02 N at 0.5 m/s on the plant, 0.4 % of its weight), or
// after kManoeuvreMaxS [s] (the integrated speed drifts).
constexpr double kHoverLearnMaxSpeedM_s = 0.5;
constexpr double kManoeuvreMaxS = 10.0;
// uavcan.protocol.NodeStatus mode OPERATIONAL: the daemon runs its loop whatever the vehicle's
// state; the state shows in the health.
constexpr std::uint8_t kNodeModeOperational = 0;

std::int64_t periodNsOf(int rate_hz) noexcept {
  return kNsPerS / std::max(rate_hz, 1);
}

std::uint8_t firstMotorOf(std::uint8_t mask) noexcept {
  return mask == 0 ? std::uint8_t{0}
                   : static_cast<std::uint8_t>(std::countr_zero(static_cast<unsigned>(mask)) + 1);
}

Setpoint levelHover(float collective_thrust) noexcept {
  return Setpoint{.attitude_wxyz = {1.0F, 0.0F, 0.0F, 0.0F},
                  .collective_thrust = collective_thrust};
}

}  // namespace

LoopCoreConfig loopCoreConfigFrom(const config::Config& config) noexcept {
  LoopCoreConfig core;
  // The controllers (control/from_config), and the idle floor they fly as the ESCs' idle.
  core.controller = control::attitudeThrustConfigFrom(config);
  core.idle_command = core.controller.airframe.idle_raw;
  core.arming_status_period_ns = periodNsOf(config.can.arming_status_rate_hz);
  core.node_status_period_ns = periodNsOf(config.can.node_status_rate_hz);
  core.setpoint_timeout_ns = std::int64_t{config.command.setpoint_timeout_ms} * kNsPerMs;
  // Thrust balancing weight with four equal motors, as a fraction of their total maximum.
  const double max_total_thrust_n = 4.0 * config.airframe.max_thrust_per_motor_n;
  const double hover = max_total_thrust_n > 0.0
                           ? config.airframe.mass_kg * kStandardGravityM_s2 / max_total_thrust_n
                           : 0.0;
  core.hover_collective_thrust = static_cast<float>(std::clamp(hover, 0.0, 1.0));
  core.period_ns = periodNsOf(config.loop.rate_hz);
  core.hover_thrust_n = config.airframe.mass_kg * kStandardGravityM_s2;
  core.hover_thrust.nominal_hover_n = core.hover_thrust_n;

  const auto& n = config.control;
  core.hover_thrust.min_ratio = n.hover_thrust_min_ratio;
  core.hover_thrust.max_ratio = n.hover_thrust_max_ratio;
  core.hover_thrust.process_noise_1_sqrt_s = n.hover_thrust_drift;
  core.recovery_enabled = config.recovery.enabled;
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  core.modes.collision_max_s = config.recovery.collision_max_s;
  core.modes.idling_timeout_s = config.recovery.idling_timeout_s;
  core.modes.target_tilt_rad = config.recovery.target_tilt_deg * kDegToRad;
  core.modes.target_rate_rad_s = config.recovery.target_rate_deg_s * kDegToRad;
  core.modes.target_dwell_s = config.recovery.target_dwell_s;
  core.modes.max_descent_m_s = config.recovery.max_descent_m_s;
  core.modes.no_rotation_rate_rad_s = config.recovery.no_rotation_rate_deg_s * kDegToRad;
  core.modes.pinned_tilt_rad = config.recovery.pinned_tilt_deg * kDegToRad;
  core.modes.pinned_rate_rad_s = config.recovery.pinned_rate_deg_s * kDegToRad;
  core.modes.pinned_dwell_s = config.recovery.pinned_dwell_s;
  core.modes.pinned_release_tilt_rad = config.recovery.pinned_release_tilt_deg * kDegToRad;
  core.modes.pinned_lever_max_s = config.recovery.pinned_lever_max_s;
  core.descent_gain_1_s = config.recovery.descent_gain;
  core.idling_command = static_cast<std::int16_t>(
      std::lround(config.recovery.idling_throttle * double{dronecan::RawCommand::kCommandMax}));
  core.motors.max_thrust_n = config.airframe.max_thrust_per_motor_n;
  core.motors.tau_up_s = config.airframe.motor_time_constant_up_s;
  core.motors.tau_down_s = config.airframe.motor_time_constant_down_s;
  return core;
}

LoopCore::LoopCore(const LoopCoreConfig& config, const Clock& clock, ImuSource& imu,
                   can::EscLink& esc, rt::SpscRing<Command>& commands, OutputSink& sink) noexcept
    : config_(config),
      clock_(clock),
      imu_(imu),
      esc_(esc),
      commands_(commands),
      sink_(sink),
      esc_monitor_(config.foreign_master_holdoff_ns, config.esc_error_holdoff_ns),
      setpoint_stream_(config.setpoint_timeout_ns, levelHover(config.hover_collective_thrust)),
      arming_schedule_(config.arming_status_period_ns, clock.nowNs()),
      node_status_schedule_(config.node_status_period_ns, clock.nowNs()),
      start_ns_(clock.nowNs()),
      controller_(config.controller),
      modes_(config.modes, config.guard != nullptr ? *config.guard : no_guard_),
      expected_thrust_(config.motors),
      hover_thrust_(config.hover_thrust),
      talking_(config.listen_ns <= 0) {}  // without a listen window the bus is ours from the start

void LoopCore::step() noexcept {
  const std::int64_t now_ns = clock_.nowNs();
  cycle_start_ns_ = now_ns;
  reportShell(now_ns);
  markStage(observer_, LoopStage::kShellReport);
  readImu(now_ns);  // marks the driver, estimator and detector stages itself (ImuPipeline)
  drainCommands();
  markStage(observer_, LoopStage::kCommands);
  esc_.poll(now_ns);
  markStage(observer_, LoopStage::kEscReceive);
  observeEscs(now_ns);
  battery_voltage_v_ = readBatteryVoltageV();  // once a cycle: control, thrust model, record
  runVehicle(now_ns);
  runResume(now_ns);
  gateSends();
  markStage(observer_, LoopStage::kVehicle);
  runFlightModes(now_ns);
  learnHoverThrust();
  markStage(observer_, LoopStage::kModes);
  computeMotorCommands(now_ns);
  markStage(observer_, LoopStage::kController);
  sendRawCommand();
  sendBroadcasts(now_ns);
  markStage(observer_, LoopStage::kCanSend);
  publishCycle(now_ns);
  markStage(observer_, LoopStage::kRecord);
  ++cycle_;
}

void LoopCore::shutdown() noexcept {
  const std::int64_t now_ns = clock_.nowNs();
  vehicle_.handleObservation(Trigger::kShutdown, vehicleInputs(), now_ns, sink_);
  (void)vehicle_.takeEntryActions();  // announced just below, in the required order
  // Explicit zeros, never silence: an ESC that merely stops hearing from us keeps its last
  // command for its timeout (AM32: 250 ms).
  motor_command_.fill(0);
  if (!talking_) {
    return;  // a core that never took the bus leaves it to the master that has it
  }
  (void)esc_.sendRawCommand(motor_command_);
  sendArmingStatus();
  arming_schedule_.sentAt(now_ns);
}

void LoopCore::reportShell(std::int64_t now_ns) noexcept {
  // At most one overrun event a second, carrying every period missed since
  // the last one: a loaded machine must not flood the journal.
  const bool due =
      overrun_reported_ns_ == 0 || now_ns - overrun_reported_ns_ >= kOverrunReportPeriodNs;
  if (missed_periods_ > missed_periods_reported_ && due) {
    overrun_reported_ns_ = now_ns;
    sink_.publish(Record::of(EventRecord{.time_ns = now_ns,
                                         .kind = EventKind::kOverrun,
                                         .value = missed_periods_ - missed_periods_reported_}));
    missed_periods_reported_ = missed_periods_;
  }
}

void LoopCore::readImu(std::int64_t now_ns) noexcept {
  imu_.setFlightContext(expected_thrust_.totalN(), modes_.accelerometerUntrusted());
  imu_.update(now_ns, sink_);
  const ImuStatus status = imu_.view().status;
  imu_lost_ = imu_status_before_ == ImuStatus::kReady && status != ImuStatus::kReady;
  imu_status_before_ = status;
}

void LoopCore::drainCommands() noexcept {
  pending_count_ = 0;
  while (pending_count_ < pending_.size() && commands_.tryPop(pending_[pending_count_])) {
    ++pending_count_;
  }
}

void LoopCore::observeEscs(std::int64_t now_ns) noexcept {
  (void)esc_monitor_.observe(esc_, now_ns, sink_);
  can_monitor_.observe(esc_.transportCounters(), now_ns, sink_);
  listenToTheBus(now_ns);
}

void LoopCore::listenToTheBus(std::int64_t now_ns) noexcept {
  const EscObservation& escs = esc_monitor_.last();
  const std::int64_t window_ns = resume_pending_ ? config_.resume_listen_ns : config_.listen_ns;
  const std::int64_t quiet_from_ns =
      escs.foreign_master_heard ? std::max(start_ns_, escs.last_foreign_master_ns) : start_ns_;
  listening_ = now_ns - quiet_from_ns < window_ns;
}

void LoopCore::gateSends() noexcept {
  // Armed, in FAILSAFE or KILLED the core commands the ESCs whatever it hears (two masters fight:
  // logged). A DISARMED one is silent while it listens, except for the cycle that announces the
  // change to DISARMED of a core that was talking: its ESCs must hear the zero and DISARMED.
  talking_ = vehicle_.state() != VehicleState::kDisarmed || !listening_ ||
             (talking_ && entry_actions_.announce_arming);
  silent_cycles_ += talking_ ? 0U : 1U;
}

void LoopCore::runVehicle(std::int64_t now_ns) noexcept {
  // The stream's timeout first: a sample arriving after a gap longer than the timeout ends the
  // old stream (and starts a new one), it does not hide the gap.
  if (setpoint_stream_.expire(now_ns)) {
    sink_.publish(Record::of(EventRecord{.time_ns = now_ns,
                                         .kind = EventKind::kSetpointTimeout,
                                         .reason = Reason::kSetpointTimeout,
                                         .from = vehicle_.state(),
                                         .to = vehicle_.state()}));
    vehicle_.handleObservation(Trigger::kSetpointTimeout, vehicleInputs(), now_ns, sink_);
  }

  for (std::size_t i = 0; i < pending_count_; ++i) {
    const Command& command = pending_[i];
    if (command.kind == CommandKind::kResumeInFlight ||
        command.kind == CommandKind::kResumeInFailsafe) {
      resume_pending_ = command;  // runResume() tries it now and every cycle until its deadline
      resume_deadline_ns_ = now_ns + config_.resume_window_ns;
      continue;
    }
    if (command.kind != CommandKind::kSetpoint) {
      // The operator's word wins over a takeover still waiting: it is refused below.
      if (resume_pending_) {
        publishResumeRefused(*resume_pending_, Reason::kOperator, now_ns);
        resume_pending_.reset();
      }
      vehicle_.handleCommand(command, vehicleInputs(), now_ns, sink_);
      continue;
    }
    // Setpoint samples come at the stream's rate: no reply per sample, only the stream's start
    // and the samples refused; the CycleRecord carries the setpoint in force.
    switch (setpoint_stream_.accept(command, now_ns)) {
      case SetpointStream::SampleResult::kAccepted:
        break;
      case SetpointStream::SampleResult::kStreamStarted:
        sink_.publish(Record::of(EventRecord{.time_ns = now_ns,
                                             .kind = EventKind::kSetpointStreamStarted,
                                             .from = vehicle_.state(),
                                             .to = vehicle_.state(),
                                             .request_id = command.request_id}));
        break;
      case SetpointStream::SampleResult::kInvalid:
        sink_.publish(Record::of(EventRecord{.time_ns = now_ns,
                                             .kind = EventKind::kCommandRefused,
                                             .reason = Reason::kInvalidSetpoint,
                                             .from = vehicle_.state(),
                                             .to = vehicle_.state(),
                                             .request_id = command.request_id}));
        break;
    }
  }

  if (imu_lost_) {
    vehicle_.handleObservation(Trigger::kImuLost, vehicleInputs(), now_ns, sink_);
  }
  const EscObservation& escs = esc_monitor_.last();
  if (escs.stale_mask != 0) {
    // A level, not an edge: the rule exists only for ARMED, so it fires once.
    vehicle_.handleObservation(Trigger::kEscStale, vehicleInputs(), now_ns, sink_,
                               firstMotorOf(escs.stale_mask));
  }

  entry_actions_ = vehicle_.takeEntryActions();
  if (entry_actions_.zero_all_motors) {
    zero_cycles_owed_.fill(config_.zero_command_cycles);
  }
  if (can_monitor_.linkReturned() && vehicle_.motorsEnabled()) {
    // The interface was down: the ESCs heard nothing and an AM32 that timed out to zero (250 ms)
    // spins again only after ArmingStatus and a zero command, as after a reboot.
    entry_actions_.announce_arming = true;
    for (std::uint8_t& owed : zero_cycles_owed_) {
      owed = std::max(owed, config_.zero_command_cycles);
    }
  }
  if (escs.rebooted_mask != 0 && vehicle_.motorsEnabled()) {
    // A rebooted AM32 has forgotten both the ArmingStatus and its zero command: tell it we are
    // armed now rather than at the next broadcast, and hold it at zero before it spins again.
    entry_actions_.announce_arming = true;
    for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
      if ((escs.rebooted_mask & (1U << motor)) != 0) {
        zero_cycles_owed_[motor] = std::max(zero_cycles_owed_[motor], config_.zero_command_cycles);
      }
    }
  }
}

void LoopCore::runResume(std::int64_t now_ns) noexcept {
  if (!resume_pending_) {
    return;
  }
  const VehicleInputs inputs = vehicleInputs();
  const Reason blocked = vehicle_.state() == VehicleState::kDisarmed
                             ? vehicle_.armBlockedBy(inputs)
                             : Reason::kNone;  // the automaton's own refusal below
  if (blocked != Reason::kNone) {
    // Waiting for the IMU's first samples and the ESCs' first esc.Status: no reply until then.
    if (now_ns >= resume_deadline_ns_) {
      publishResumeRefused(*resume_pending_, blocked, now_ns);
      resume_pending_.reset();
    }
    return;
  }
  vehicle_.handleCommand(*resume_pending_, inputs, now_ns, sink_);
  resume_pending_.reset();
  const VehicleState resumed = vehicle_.state();
  if (resumed != VehicleState::kArmed && resumed != VehicleState::kFailsafe) {
    return;
  }
  // The ESCs stopped on their timeout when the old daemon died, and an AM32 spins again only
  // after ArmingStatus and a zero command: both now, whichever state the vehicle resumed in.
  (void)vehicle_.takeEntryActions();
  entry_actions_.announce_arming = true;
  zero_cycles_owed_.fill(config_.zero_command_cycles);
  // In the air: FAILSAFE flies its level descent, NORMAL holds level hover.
  flying_ = true;
  if (resumed == VehicleState::kFailsafe) {
    return;
  }
  // The stream the predecessor flew died with it: without a new one within the setpoint
  // timeout, FAILSAFE, as for any stream that stopped.
  setpoint_stream_.resumeAt(now_ns);
  if (config_.recovery_enabled && imu_.view().status == ImuStatus::kReady) {
    publishModeChange(modes_.resume(now_ns), now_ns);
    descent_m_s_ = 0.0;
    recovery_setpoint_ = control::levelAttitudeOf(imu_.view().attitude);
    controller_.reset();
  }
}

void LoopCore::publishResumeRefused(const Command& resume, Reason reason,
                                    std::int64_t now_ns) noexcept {
  sink_.publish(Record::of(EventRecord{.time_ns = now_ns,
                                       .kind = EventKind::kCommandRefused,
                                       .reason = reason,
                                       .from = vehicle_.state(),
                                       .to = vehicle_.state(),
                                       .request_id = resume.request_id}));
}

void LoopCore::runFlightModes(std::int64_t now_ns) noexcept {
  const ImuView& imu = imu_.view();
  if (imu.collisions > collisions_reported_) {
    collisions_reported_ = imu.collisions;
    sink_.publish(
        Record::of(EventRecord{.time_ns = now_ns,
                               .kind = EventKind::kCollision,
                               .from = vehicle_.state(),
                               .to = vehicle_.state(),
                               .value = imu.collisions,
                               .mode_from = modes_.mode(),
                               .mode_to = modes_.mode(),
                               .peak_m_s2 = static_cast<float>(imu.collision_peak_m_s2),
                               .delta_v_m_s = static_cast<float>(imu.collision_delta_v_m_s)}));
  }
  if (vehicle_.state() != VehicleState::kArmed || !config_.recovery_enabled ||
      imu.status != ImuStatus::kReady) {
    publishModeChange(modes_.reset(now_ns), now_ns);
    descent_m_s_ = 0.0;
    descent_arrest_s_ = -1.0;
    return;
  }
  integrateDescent();
  followDescentArrest();
  const control::ModeTransition t =
      modes_.step({.now_ns = now_ns,
                   .collision_detected = imu.collision_detected,
                   .contact_active = imu.collision_in_contact,
                   .strong_collision = imu.collision_strong,
                   .state = control::tiltCoordinates(imu.attitude, imu.rate_rad_s),
                   .descent_m_s = descent_m_s_,
                   .residual_xy_m_s2 = imu.residual_xy_m_s2,
                   .thrust_axis_world = imu.attitude * -Eigen::Vector3d::UnitZ()});
  publishModeChange(t, now_ns);
  if (t.from == control::FlightMode::kRecovery && t.to == control::FlightMode::kNormal &&
      modes_.thrustWasCut()) {
    descent_arrest_s_ = 0.0;  // RECOVERY let go below max_descent: NORMAL stops the rest
    descent_settled_s_ = 0.0;
  }
  const bool lever_ended =
      t.cause == control::ModeCause::kOffTheWall || t.cause == control::ModeCause::kLeverTimeout;
  if (t.to == control::FlightMode::kRecovery &&
      (t.from != control::FlightMode::kRecovery || lever_ended)) {
    // Level with the heading the vehicle has now (the lever turns it in yaw too); the controller
    // starts from a clean attitude memory and keeps the rate integral NORMAL learnt (the motors
    // are the same after a hit).
    recovery_setpoint_ = control::levelAttitudeOf(imu.attitude);
    controller_.reset();
  }
}

void LoopCore::integrateDescent() noexcept {
  const double dt_s = static_cast<double>(config_.period_ns) * 1e-9;
  const double accel_down_m_s2 = imu_.view().accel_world_m_s2.z();
  descent_m_s_ += accel_down_m_s2 * dt_s;
  if (modes_.mode() == control::FlightMode::kNormal && descent_arrest_s_ < 0.0) {
    descent_m_s_ -= descent_m_s_ * dt_s / kNormalSpeedLeakS;
  }
}

void LoopCore::followDescentArrest() noexcept {
  if (descent_arrest_s_ < 0.0) {
    return;
  }
  if (modes_.mode() != control::FlightMode::kNormal) {
    descent_arrest_s_ = -1.0;  // a new collision: RECOVERY arrests again
    return;
  }
  const double dt_s = static_cast<double>(config_.period_ns) * 1e-9;
  descent_arrest_s_ += dt_s;
  descent_settled_s_ =
      std::abs(descent_m_s_) < kDescentSettledM_s ? descent_settled_s_ + dt_s : 0.0;
  // Stopped, or long enough that the integrated speed's drift would matter more than the fall.
  if (descent_settled_s_ >= kDescentSettleS || descent_arrest_s_ >= kDescentArrestMaxS) {
    descent_arrest_s_ = -1.0;
  }
}

double LoopCore::descentArrestFactor() const noexcept {
  // Thrust that stops a vertical speed v within 1 / descent_gain: m (g + gain v) over m g.
  return std::clamp(1.0 + config_.descent_gain_1_s * descent_m_s_ / kStandardGravityM_s2, 0.0, 3.0);
}

void LoopCore::publishModeChange(const control::ModeTransition& t, std::int64_t now_ns) noexcept {
  if (t.cause == control::ModeCause::kNone) {
    return;
  }
  sink_.publish(Record::of(EventRecord{.time_ns = now_ns,
                                       .kind = EventKind::kModeChanged,
                                       .from = vehicle_.state(),
                                       .to = vehicle_.state(),
                                       .mode_from = t.from,
                                       .mode_to = t.to,
                                       .mode_cause = t.cause,
                                       .peak_m_s2 = static_cast<float>(t.guard_value)}));
}

double LoopCore::readBatteryVoltageV() const noexcept {
  double sum = 0.0;
  int count = 0;
  for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
    const can::EscReport& report = esc_.report(motor);
    if (report.status_seen && report.voltage_v > 0.0F) {
      sum += static_cast<double>(report.voltage_v);
      ++count;
    }
  }
  return count > 0 ? sum / count : 0.0;  // 0: the motor model falls back to nominal
}

void LoopCore::leverOffTheWall() noexcept {
  // Pinned: one motor at full thrust on its longest arm toward level, the others at the idle
  // floor. The controller's allocation raises the collective for torque room, and that thrust
  // presses the vehicle into the wall more than it turns it (docs/REACHABILITY.md, the lever).
  const Eigen::Vector3d up_body = imu_.view().attitude.conjugate() * -Eigen::Vector3d::UnitZ();
  allMotors(config_.idle_command);
  motor_command_.at(controller_.allocator().leverMotor(up_body)) =
      dronecan::RawCommand::kCommandMax;
}

void LoopCore::allMotors(std::int16_t command) noexcept {
  motor_command_.fill(command);
}

void LoopCore::runController(const Eigen::Quaterniond& q_setpoint, double collective_n,
                             control::ControlProfile profile, std::int64_t now_ns,
                             bool integral_may_learn) noexcept {
  const ImuView& imu = imu_.view();
  const double dt_s =
      controlling_ && last_control_ns_ > 0
          ? std::clamp(static_cast<double>(now_ns - last_control_ns_) * 1e-9, 0.0, 0.1)
          : static_cast<double>(config_.period_ns) * 1e-9;
  control_ = controller_.step({.q_world_from_body = imu.attitude,
                               .rate_rad_s = imu.rate_rad_s,
                               .q_setpoint = q_setpoint,
                               .collective_thrust_n = collective_n,
                               .battery_voltage_v = battery_voltage_v_,
                               .dt_s = dt_s,
                               .profile = profile,
                               .integral_may_learn = integral_may_learn});
  motor_command_ = control_.raw_command;
  controlling_ = true;
  last_control_ns_ = now_ns;
}

bool LoopCore::learnsHoverThrust() const noexcept {
  const ImuView& imu = imu_.view();
  // Flying under the controller's last commands (what the sample measured), with the thrust axis
  // reading the rotors alone: no contact, no tumble's transient, nothing clipped by the
  // allocation (then the model's thrust is not what was asked for).
  const bool flying_controlled =
      flying_ && controlling_ && imu.status == ImuStatus::kReady && imu.samples_this_cycle > 0;
  const bool mode_clean =
      vehicle_.state() == VehicleState::kFailsafe ||
      (vehicle_.state() == VehicleState::kArmed && modes_.mode() == control::FlightMode::kNormal);
  const control::AllocationStatus& a = control_.allocation;
  const bool unsaturated =
      !a.roll_pitch_saturated && !a.collective_raised && !a.collective_lowered && !a.yaw_saturated;
  // Near the setpoint: far from it (a righting flip, a vehicle held) the modelled thrust is the
  // least true (the motors' lag at full swing) and the rotors may not be what carries it.
  const bool near_setpoint = control_.attitude.tilt_rad <= kHoverLearnMaxTiltErrorRad;
  return flying_controlled && mode_clean && unsaturated && near_setpoint && !imu.collision_active &&
         !modes_.accelerometerUntrusted() && !manoeuvre_.active;
}

void LoopCore::followManoeuvre() noexcept {
  // A vehicle that fell (or climbed) fast in a manoeuvre far from its setpoint has drag along
  // its thrust axis (0.5 N at 6 m/s on the plant, a tenth of its weight): the thrust axis then
  // reads more than the rotors. The vertical speed is integrated from the manoeuvre's start, and
  // learning waits until it is small again (or kManoeuvreMaxS, the integral's drift).
  const double dt_s = static_cast<double>(config_.period_ns) * 1e-9;
  const bool far = !controlling_ || control_.attitude.tilt_rad > kHoverLearnMaxTiltErrorRad ||
                   modes_.mode() != control::FlightMode::kNormal;
  if (far && !manoeuvre_.active) {
    manoeuvre_ = {.active = true};
  }
  if (!manoeuvre_.active) {
    return;
  }
  manoeuvre_.speed_down_m_s += imu_.view().accel_world_m_s2.z() * dt_s;
  manoeuvre_.elapsed_s += dt_s;
  const bool slow = std::abs(manoeuvre_.speed_down_m_s) < kHoverLearnMaxSpeedM_s;
  if ((!far && slow) || manoeuvre_.elapsed_s >= kManoeuvreMaxS) {
    manoeuvre_ = {};
  }
}

void LoopCore::learnHoverThrust() noexcept {
  hover_thrust_.predict(static_cast<double>(config_.period_ns) * 1e-9);
  if (flying_ && imu_.view().status == ImuStatus::kReady) {
    followManoeuvre();
  } else {
    manoeuvre_ = {};
  }
  if (!learnsHoverThrust()) {
    return;
  }
  // The specific force back in the body (eq. 11 undone), along the thrust axis -z (FRD).
  const ImuView& imu = imu_.view();
  const Eigen::Vector3d specific_force_body =
      imu.attitude.conjugate() *
      (imu.accel_world_m_s2 - Eigen::Vector3d(0.0, 0.0, kStandardGravityM_s2));
  (void)hover_thrust_.update(expected_thrust_.totalN(), -specific_force_body.z());
}

void LoopCore::computeMotorCommands(std::int64_t now_ns) noexcept {
  const bool was_controlling = controlling_;
  controlling_ = false;
  const VehicleState state = vehicle_.state();
  const ImuView& imu = imu_.view();
  if (!vehicle_.motorsEnabled()) {
    allMotors(0);
    flying_ = false;
  } else if (state == VehicleState::kArmed) {
    flying_ = flying_ || setpoint_stream_.streaming();
    switch (modes_.mode()) {
      case control::FlightMode::kNormal:
        if (flying_ && imu.status == ImuStatus::kReady) {
          const Setpoint& s = setpoint_stream_.current();
          const Eigen::Quaterniond q(
              static_cast<double>(s.attitude_wxyz[0]), static_cast<double>(s.attitude_wxyz[1]),
              static_cast<double>(s.attitude_wxyz[2]), static_cast<double>(s.attitude_wxyz[3]));
          // The stream's collective is the configured vehicle's: scaled by the learnt hover ratio,
          // its hover value holds the real one up.
          // After a recovery, until the fall has stopped, the descent arrest rides on it.
          const double arrest = descent_arrest_s_ >= 0.0 ? descentArrestFactor() : 1.0;
          const double collective_n = static_cast<double>(s.collective_thrust) * 4.0 *
                                      config_.controller.airframe.max_thrust_per_motor_n *
                                      hover_thrust_.ratio() * arrest;
          runController(q.normalized(), collective_n, control::ControlProfile::kNormal, now_ns);
        } else {
          allMotors(config_.idle_command);  // armed on the ground: idle until a stream flies it
        }
        break;
      case control::FlightMode::kCollision:
        if (!modes_.holdsThrust()) {
          allMotors(config_.idle_command);  // else the motors keep last cycle's command
        }
        break;
      case control::FlightMode::kIdling:
        allMotors(config_.idling_command);
        break;
      case control::FlightMode::kRecovery:
        if (modes_.levering()) {
          leverOffTheWall();
          break;
        }
        runController(
            recovery_setpoint_,
            hover_thrust_.hoverThrustN() * (modes_.thrustWasCut() ? descentArrestFactor() : 1.0),
            control::ControlProfile::kRecovery, now_ns,
            static_cast<double>(now_ns - modes_.enteredNs()) * 1e-9 >= kRecoveryLearnsAfterS);
        break;
    }
  } else {  // FAILSAFE
    const double descent_n = config_.failsafe_descent_fraction * hover_thrust_.hoverThrustN();
    if (!flying_) {
      allMotors(config_.idle_command);
    } else if (imu.status == ImuStatus::kReady) {
      runController(control::levelAttitudeOf(imu.attitude), descent_n,
                    control::ControlProfile::kNormal, now_ns);
    } else {
      // No attitude: equal thrust on all four, the descent thrust open loop.
      const double per_motor = descent_n / 4.0;
      const double command =
          std::sqrt(per_motor / config_.controller.airframe.max_thrust_per_motor_n);
      allMotors(static_cast<std::int16_t>(std::clamp(
          std::lround(command * double{dronecan::RawCommand::kCommandMax}),
          static_cast<long>(config_.idle_command), long{dronecan::RawCommand::kCommandMax})));
    }
  }
  if (!flying_) {
    // On the ground (or disarmed) a new flight starts from the configured vehicle: the hover
    // thrust is unobservable there and the integral has nothing to hold.
    hover_thrust_.reset();
    controller_.resetIntegral();
  }
  if (controlling_ && !was_controlling) {
    // Entering closed loop: the next dt is one period, the memories are fresh.
    last_control_ns_ = now_ns;
  }
  if (!controlling_) {
    control_ = {};
  }
  for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
    if (zero_cycles_owed_[motor] > 0) {
      motor_command_[motor] = 0;
    }
  }
  expected_thrust_.update(motor_command_, battery_voltage_v_,
                          static_cast<double>(config_.period_ns) * 1e-9);
}

void LoopCore::sendRawCommand() noexcept {
  if (!talking_) {
    return;  // the zeros owed stay owed until the core talks
  }
  const can::SendResult result = esc_.sendRawCommand(motor_command_);
  // A second clock read (vDSO): how long after the cycle's start the RawCommand left, which the
  // shell reports and the HIL tests use to judge the schedule from the bus's timestamps.
  last_send_offset_ns_ = clock_.nowNs() - cycle_start_ns_;
  if (result != can::SendResult::kSent) {
    return;  // a zero that did not reach the bus does not count as seen
  }
  for (std::uint8_t& owed : zero_cycles_owed_) {
    if (owed > 0) {
      --owed;
    }
  }
}

void LoopCore::sendBroadcasts(std::int64_t now_ns) noexcept {
  if (!talking_) {
    entry_actions_ = {};  // nothing to announce: the ESCs never heard this core
    return;
  }
  if (entry_actions_.announce_arming) {
    sendArmingStatus();
    arming_schedule_.sentAt(now_ns);
  } else if (arming_schedule_.due(now_ns)) {
    sendArmingStatus();
  }
  if (node_status_schedule_.due(now_ns)) {
    const auto uptime_s = static_cast<std::uint32_t>((now_ns - start_ns_) / kNsPerS);
    (void)esc_.sendNodeStatus(uptime_s, static_cast<std::uint8_t>(vehicle_.health()),
                              kNodeModeOperational);
  }
  entry_actions_ = {};
}

void LoopCore::sendArmingStatus() noexcept {
  (void)esc_.sendArmingStatus(vehicle_.motorsEnabled());
}

void LoopCore::publishCycle(std::int64_t now_ns) noexcept {
  const EscObservation& escs = esc_monitor_.last();
  const Setpoint& setpoint = setpoint_stream_.current();
  const can::EscLinkCounters& link = esc_.counters();
  CycleRecord record{};
  record.time_ns = now_ns;
  record.cycle = cycle_;
  record.state = vehicle_.state();
  record.esc_stale_mask = escs.stale_mask;
  record.esc_error_mask = escs.error_mask;
  record.setpoint_from_stream = setpoint_stream_.streaming();
  record.bus_listening = !talking_;
  record.command = motor_command_;
  record.esc_rpm = escs.rpm;
  record.setpoint_attitude_wxyz = setpoint.attitude_wxyz;
  record.setpoint_collective_thrust = setpoint.collective_thrust;
  record.late_wakeups = late_wakeups_;
  record.missed_periods = missed_periods_;
  record.can_tx_dropped = link.send_dropped + link.send_failed;
  const ImuView& imu = imu_.view();
  record.imu_status = imu.status;
  record.imu_samples = imu.samples_this_cycle;
  record.imu_sample_time_ns = imu.sample_time_ns;
  record.imu_samples_total = imu.samples_total;
  record.imu_fifo_overflows = imu.fifo_overflows;
  record.mode = modes_.mode();
  record.collision_active = imu.collision_active;
  record.collision_strong = imu.collision_strong;
  record.horizontal_residual_m_s2 = static_cast<float>(imu.horizontal_residual_m_s2);
  record.collision_peak_m_s2 = static_cast<float>(imu.collision_peak_m_s2);
  record.collision_delta_v_m_s = static_cast<float>(imu.collision_delta_v_m_s);
  record.guard_value = static_cast<float>(modes_.guardValue());
  for (int axis = 0; axis < 3; ++axis) {
    const auto i = static_cast<std::size_t>(axis);
    record.rate_setpoint_rad_s[i] = static_cast<float>(control_.rate_setpoint_rad_s[axis]);
    record.torque_setpoint_n_m[i] = static_cast<float>(control_.torque_setpoint_n_m[axis]);
  }
  record.collective_setpoint_n = static_cast<float>(control_.collective_setpoint_n);
  record.allocation_saturated = control_.allocation.roll_pitch_saturated;
  record.battery_voltage_v = static_cast<float>(battery_voltage_v_);
  record.hover_thrust_ratio = static_cast<float>(hover_thrust_.ratio());
  for (int axis = 0; axis < 3; ++axis) {
    record.rate_integral_n_m[static_cast<std::size_t>(axis)] =
        static_cast<float>(controller_.rateIntegral()[axis]);
  }
  record.imu_samples_lost = imu.samples_lost;
  record.imu_errors = imu.errors;
  record.attitude_wxyz = {
      static_cast<float>(imu.attitude.w()), static_cast<float>(imu.attitude.x()),
      static_cast<float>(imu.attitude.y()), static_cast<float>(imu.attitude.z())};
  for (int axis = 0; axis < 3; ++axis) {
    const auto i = static_cast<std::size_t>(axis);
    record.rate_rad_s[i] = static_cast<float>(imu.rate_rad_s[axis]);
    record.accel_world_m_s2[i] = static_cast<float>(imu.accel_world_m_s2[axis]);
    record.gyro_bias_rad_s[i] = static_cast<float>(imu.gyro_bias_rad_s[axis]);
  }
  recordInputs(record);
  sink_.publish(Record::of(record));
}

void LoopCore::recordInputs(CycleRecord& record) const noexcept {
  const auto offset = [&record](std::int64_t time_ns) {
    return static_cast<std::int32_t>(
        std::clamp<std::int64_t>(time_ns - record.time_ns, EscFeedback::kStatusTooOld, 0));
  };
  const ImuView& imu = imu_.view();
  record.imu_driver_running = imu.driver_running;
  record.imu_raw = imu.raw;
  record.commands_taken = static_cast<std::uint8_t>(pending_count_);
  for (std::size_t i = 0; i < std::min(pending_count_, kRecordedCommands); ++i) {
    record.commands[i] = pending_[i];
  }
  for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
    const can::EscReport& report = esc_.report(motor);
    record.esc[motor] =
        EscFeedback{.status_offset_ns = report.status_seen ? offset(report.status_time_ns)
                                                           : EscFeedback::kStatusNever,
                    .voltage_v = report.voltage_v,
                    .error_count = report.error_count,
                    .reboots = report.reboots};
  }
  const std::uint64_t foreign = esc_.foreignMasterTransfers();
  record.foreign_raw_commands =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(foreign, UINT32_MAX));
  record.foreign_raw_command_offset_ns =
      foreign > 0 ? offset(esc_.lastForeignMasterNs()) : EscFeedback::kStatusNever;
}

VehicleInputs LoopCore::vehicleInputs() const noexcept {
  const EscObservation& escs = esc_monitor_.last();
  return VehicleInputs{.esc_stale_mask = escs.stale_mask,
                       .esc_error_mask = escs.error_mask,
                       .foreign_master_recent =
                           escs.foreign_master_recent || (listening_ && escs.foreign_master_heard),
                       .bus_listening = listening_,
                       .imu_ready = imu_.view().status == ImuStatus::kReady};
}

}  // namespace qrecover::daemon
