#include "tools/emulator/EmulatedEsc.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "can/dronecan/MessageCodec.hpp"

namespace qrecover::emu {
namespace {

constexpr double kNsPerS = 1e9;

// What an AM32 ESC listens to; everything else is counted as an unknown type.
dronecan::Reassembler makeReassembler() noexcept {
  dronecan::Reassembler rx;
  rx.registerType(dronecan::RawCommand::kDescriptor);
  rx.registerType(dronecan::ArmingStatus::kDescriptor);
  return rx;
}

}  // namespace

const char* toString(OutputReason reason) noexcept {
  switch (reason) {
    case OutputReason::kCommand:
      return "command";
    case OutputReason::kDisarmed:
      return "disarmed";
    case OutputReason::kTimeout:
      return "timeout";
    case OutputReason::kReboot:
      return "reboot";
  }
  return "unknown";
}

EmulatedEsc::EmulatedEsc(can::CanTransport& transport, const EmulatedEscConfig& config) noexcept
    : transport_(transport), config_(config), rx_(makeReassembler()) {}

void EmulatedEsc::step(std::int64_t now_ns) noexcept {
  can::CanFrame frame;
  for (std::size_t taken = 0; taken < config_.max_frames_per_step && transport_.receive(frame);
       ++taken) {
    accept(frame);
  }
  advance(now_ns);
}

void EmulatedEsc::start(std::int64_t now_ns) noexcept {
  started_ = true;
  boot_ns_ = now_ns;
  speed_time_ns_ = now_ns;
  next_status_ns_ = now_ns;  // AM32 sends both at once after start-up
  next_node_status_ns_ = now_ns;
}

void EmulatedEsc::accept(const can::CanFrame& frame) noexcept {
  ++counters_.frames_received;
  const dronecan::RxResult result = rx_.accept(frame);
  if (result.outcome != dronecan::RxOutcome::kTransferComplete) {
    return;
  }
  const dronecan::Transfer& transfer = result.transfer;
  // A frame without a receive stamp is taken as arriving at the last step.
  const std::int64_t time_ns = transfer.timestamp_ns != 0 ? transfer.timestamp_ns : speed_time_ns_;
  if (!started_) {
    start(time_ns);
  }
  if (const auto command = dronecan::decodeAs<dronecan::RawCommand>(transfer)) {
    ++counters_.raw_commands;
    // As AM32: a command array too short for our slot is not for us, and does not count as a
    // command (it does not hold off the timeout).
    if (command->count <= config_.esc_index) {
      ++counters_.commands_without_slot;
      return;
    }
    onRawCommand(command->cmd[config_.esc_index], time_ns);
  } else if (const auto arming = dronecan::decodeAs<dronecan::ArmingStatus>(transfer)) {
    ++counters_.arming_status;
    onArmingStatus(arming->status, time_ns);
  }
}

void EmulatedEsc::onRawCommand(std::int16_t command, std::int64_t time_ns) noexcept {
  ++counters_.commands_for_us;
  ++commands_since_node_status_;
  have_command_ = true;
  last_command_ns_ = time_ns;
  if (command < 0) {
    ++counters_.negative_commands;
    command = 0;  // not bidirectional: reverse is zero throttle
  }
  if (!armed_) {
    if (command != 0) {
      ++counters_.rejected_disarmed;
    }
    return;
  }
  if (command == 0) {
    enabled_ = true;
    setOutput(0, OutputReason::kCommand, time_ns);
    return;
  }
  if (!enabled_) {
    ++counters_.rejected_before_zero;
    return;
  }
  setOutput(command, OutputReason::kCommand, time_ns);
}

void EmulatedEsc::onArmingStatus(std::uint8_t status, std::int64_t time_ns) noexcept {
  const bool armed = status == dronecan::ArmingStatus::kStatusFullyArmed;
  if (armed && !armed_) {
    enabled_ = false;  // a zero command since this arming is needed
  }
  armed_ = armed;
  if (!armed) {
    enabled_ = false;
    setOutput(0, OutputReason::kDisarmed, time_ns);
  }
}

void EmulatedEsc::advance(std::int64_t now_ns) noexcept {
  if (!started_) {
    start(now_ns);
  }
  if (have_command_ && now_ns - last_command_ns_ >= config_.command_timeout_ns) {
    have_command_ = false;
    ++counters_.timeouts;
    if (config_.require_zero_after_timeout) {
      enabled_ = false;
    }
    setOutput(0, OutputReason::kTimeout, now_ns);
  }
  updateSpeed(now_ns);
  sendTelemetry(now_ns);
}

void EmulatedEsc::setOutput(std::int16_t output, OutputReason reason,
                            std::int64_t time_ns) noexcept {
  if (output == output_) {
    return;
  }
  updateSpeed(time_ns);  // the old output drove the speed until now
  output_ = output;
  if (observer_ != nullptr) {
    observer_->onOutputChange(*this, time_ns, output_, reason);
  }
}

void EmulatedEsc::setRotorTelemetry(double speed_rpm, float voltage_v, float current_a) noexcept {
  plant_attached_ = true;
  speed_rpm_ = speed_rpm;
  voltage_v_ = voltage_v;
  current_a_ = current_a;
}

void EmulatedEsc::updateSpeed(std::int64_t now_ns) noexcept {
  if (plant_attached_) {
    return;  // the plant's motor model is the speed
  }
  if (now_ns <= speed_time_ns_) {
    return;  // a stamp a little behind the last step: that time is already integrated
  }
  const double dt_s = static_cast<double>(now_ns - speed_time_ns_) / kNsPerS;
  speed_time_ns_ = now_ns;
  const double target_rpm = static_cast<double>(output_) /
                            static_cast<double>(dronecan::RawCommand::kCommandMax) *
                            config_.full_scale_rpm;
  // The exact solution of tau * dw/dt = target - w over dt, so that the response does not depend
  // on the step size: after one time constant the speed has covered 63.2 % of the step.
  const double fraction =
      config_.time_constant_s > 0.0 ? 1.0 - std::exp(-dt_s / config_.time_constant_s) : 1.0;
  speed_rpm_ += (target_rpm - speed_rpm_) * fraction;
}

template <typename T>
void EmulatedEsc::publish(const T& message, std::uint64_t& sent) noexcept {
  if (silent_) {
    ++counters_.silenced;
    return;
  }
  const std::optional<std::uint8_t> transfer_id = transfer_ids_.next(T::kDataTypeId);
  std::array<can::CanFrame, dronecan::kMaxFramesOf<T>> frames{};
  const std::size_t count =
      transfer_id
          ? dronecan::encodeFrames(message, config_.priority, config_.node_id, *transfer_id, frames)
          : 0;
  if (count == 0) {
    ++counters_.send_failures;
    return;
  }
  for (std::size_t i = 0; i < count; ++i) {
    if (transport_.send(frames[i]) != can::SendResult::kSent) {
      ++counters_.send_failures;  // the rest of a broken transfer is of no use
      return;
    }
  }
  ++sent;
}

void EmulatedEsc::sendTelemetry(std::int64_t now_ns) noexcept {
  // Due times advance by whole periods, as AM32's do, so that the rates are exact; after a
  // stall the schedule restarts from now rather than sending a burst.
  if (now_ns >= next_status_ns_) {
    next_status_ns_ += config_.status_period_ns;
    if (next_status_ns_ <= now_ns) {
      next_status_ns_ = now_ns + config_.status_period_ns;
    }
    const double load = std::min(std::abs(speed_rpm_) / config_.full_scale_rpm, 1.0);
    const float current_a =
        plant_attached_ ? current_a_
                        : config_.idle_current_a +
                              config_.full_speed_current_a * static_cast<float>(load * load * load);
    const dronecan::EscStatus status{
        .error_count = error_count_,
        .voltage_v = plant_attached_ ? voltage_v_ : config_.supply_voltage_v,
        .current_a = current_a,
        .temperature_k =
            config_.ambient_temperature_k + config_.temperature_rise_k_per_a * current_a,
        .rpm = static_cast<std::int32_t>(std::lround(speed_rpm_)),
        .power_rating_pct = static_cast<std::uint8_t>(
            std::lround(100.0 * output_ / dronecan::RawCommand::kCommandMax)),
        .esc_index = config_.esc_index};
    publish(status, counters_.status_sent);
  }
  if (now_ns >= next_node_status_ns_) {
    next_node_status_ns_ += config_.node_status_period_ns;
    if (next_node_status_ns_ <= now_ns) {
      next_node_status_ns_ = now_ns + config_.node_status_period_ns;
    }
    // As AM32: the vendor-specific code carries the commands received since the last NodeStatus,
    // about the command rate [1/s].
    const dronecan::NodeStatus heartbeat{
        .uptime_sec = uptimeS(now_ns),
        .health = health_,
        .mode = dronecan::NodeStatus::Mode::kOperational,
        .sub_mode = 0,
        .vendor_specific_status_code = commands_since_node_status_};
    commands_since_node_status_ = 0;
    publish(heartbeat, counters_.node_status_sent);
  }
}

void EmulatedEsc::reboot(std::int64_t now_ns) noexcept {
  ++counters_.reboots;
  setOutput(0, OutputReason::kReboot, now_ns);
  updateSpeed(now_ns);
  armed_ = false;  // learnt again from the next ArmingStatus broadcast
  enabled_ = false;
  have_command_ = false;
  error_count_ = 0;
  health_ = dronecan::NodeStatus::Health::kOk;
  commands_since_node_status_ = 0;
  transfer_ids_ = dronecan::TransferIdCounters{};
  rx_ = makeReassembler();
  start(now_ns);  // the speed is kept: the rotor coasts, whatever the firmware does
}

std::uint32_t EmulatedEsc::uptimeS(std::int64_t now_ns) const noexcept {
  return now_ns > boot_ns_ ? static_cast<std::uint32_t>((now_ns - boot_ns_) / 1'000'000'000) : 0U;
}

}  // namespace qrecover::emu
