#include "daemon/core/LoopCore.hpp"

#include <algorithm>
#include <bit>
#include <cmath>

#include "can/dronecan/RawCommand.hpp"

namespace qrecover::daemon {
namespace {

constexpr std::int64_t kNsPerS = 1'000'000'000;
constexpr std::int64_t kNsPerMs = 1'000'000;
constexpr double kStandardGravityM_s2 = 9.80665;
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
  // The schema bounds idle_throttle to [0, 0.3]: the product fits int14 and the cast is exact.
  core.idle_command = static_cast<std::int16_t>(
      std::lround(config.esc.idle_throttle * double{dronecan::RawCommand::kCommandMax}));
  core.arming_status_period_ns = periodNsOf(config.can.arming_status_rate_hz);
  core.node_status_period_ns = periodNsOf(config.can.node_status_rate_hz);
  core.setpoint_timeout_ns = std::int64_t{config.command.setpoint_timeout_ms} * kNsPerMs;
  // Thrust balancing weight with four equal motors, as a fraction of their total maximum.
  const double max_total_thrust_n = 4.0 * config.airframe.max_thrust_per_motor_n;
  const double hover = max_total_thrust_n > 0.0
                           ? config.airframe.mass_kg * kStandardGravityM_s2 / max_total_thrust_n
                           : 0.0;
  core.hover_collective_thrust = static_cast<float>(std::clamp(hover, 0.0, 1.0));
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
      esc_monitor_(config.foreign_master_holdoff_ns),
      setpoint_stream_(config.setpoint_timeout_ns, levelHover(config.hover_collective_thrust)),
      arming_schedule_(config.arming_status_period_ns, clock.nowNs()),
      node_status_schedule_(config.node_status_period_ns, clock.nowNs()),
      start_ns_(clock.nowNs()) {}

void LoopCore::step() noexcept {
  const std::int64_t now_ns = clock_.nowNs();
  reportShell(now_ns);
  readImu(now_ns);
  drainCommands();
  esc_.poll(now_ns);
  observeEscs(now_ns);
  runVehicle(now_ns);
  computeMotorCommands();
  sendRawCommand();
  sendBroadcasts(now_ns);
  publishCycle(now_ns);
  ++cycle_;
}

void LoopCore::shutdown() noexcept {
  const std::int64_t now_ns = clock_.nowNs();
  vehicle_.handleObservation(Trigger::kShutdown, vehicleInputs(), now_ns, sink_);
  (void)vehicle_.takeEntryActions();  // announced just below, in the required order
  // Explicit zeros, never silence: an ESC that merely stops hearing from us keeps its last
  // command for its timeout (AM32: 250 ms).
  motor_command_.fill(0);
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
    if (command.kind != CommandKind::kSetpoint) {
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

void LoopCore::computeMotorCommands() noexcept {
  const std::int16_t armed_command = vehicle_.motorsEnabled() ? config_.idle_command : 0;
  for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
    motor_command_[motor] = zero_cycles_owed_[motor] > 0 ? std::int16_t{0} : armed_command;
  }
}

void LoopCore::sendRawCommand() noexcept {
  const can::SendResult result = esc_.sendRawCommand(motor_command_);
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
  record.setpoint_from_stream = setpoint_stream_.streaming();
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
  sink_.publish(Record::of(record));
}

VehicleInputs LoopCore::vehicleInputs() const noexcept {
  const EscObservation& escs = esc_monitor_.last();
  return VehicleInputs{.esc_stale_mask = escs.stale_mask,
                       .foreign_master_recent = escs.foreign_master_recent,
                       .imu_ready = imu_.view().status == ImuStatus::kReady};
}

}  // namespace qrecover::daemon
