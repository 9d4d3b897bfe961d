#include "can/esc/EscLink.hpp"

#include <algorithm>
#include <optional>

#include "can/dronecan/FrameId.hpp"

namespace qrecover::can {
namespace {

const EscReport kNoReport{};

// The transport stamps frames on the loop's clock; a stamp of 0 (none) or from the future
// (a clock mix-up) would make a status look fresher than it is, so it falls back to `now_ns`.
std::int64_t receiveTime(std::int64_t stamp_ns, std::int64_t now_ns) noexcept {
  return stamp_ns > 0 && stamp_ns <= now_ns ? stamp_ns : now_ns;
}

}  // namespace

// RawCommand, esc.Status, NodeStatus and ArmingStatus: what a master listens to (the first and
// the last only to hear another master). Each ESC has a session of its own for its multi-frame
// esc.Status.
dronecan::Reassembler makeEscLinkReassembler(const EscLinkConfig& config) noexcept {
  dronecan::Reassembler rx;
  rx.registerType(dronecan::RawCommand::kDescriptor);
  rx.registerType(dronecan::EscStatus::kDescriptor);
  rx.registerType(dronecan::NodeStatus::kDescriptor);
  rx.registerType(dronecan::ArmingStatus::kDescriptor);
  for (const std::uint8_t node_id : config.node_ids) {
    rx.reserveSession(node_id);
  }
  return rx;
}

EscLink::EscLink(CanTransport& transport, const EscLinkConfig& config) noexcept
    : transport_(transport), config_(config), rx_(makeEscLinkReassembler(config)) {}

template <dronecan::DroneCanMessage T>
SendResult EscLink::publish(const T& message, std::uint8_t priority, std::uint64_t& sent) noexcept {
  // The transfer id advances even if the send fails: receivers only need it to change.
  const std::optional<std::uint8_t> transfer_id = transfer_ids_.next(T::kDataTypeId);
  std::array<CanFrame, dronecan::kMaxFramesOf<T>> frames{};
  const std::size_t count =
      transfer_id
          ? dronecan::encodeFrames(message, priority, config_.own_node_id, *transfer_id, frames)
          : 0;
  if (count == 0) {  // a header field out of range (the config): nothing can go out
    ++counters_.send_failed;
    return SendResult::kError;
  }
  for (std::size_t i = 0; i < count; ++i) {
    // A transfer missing a frame is lost anyway: stop at the first frame not sent.
    const SendResult result = transport_.send(frames[i]);
    if (result == SendResult::kDroppedQueueFull) {
      ++counters_.send_dropped;
      return result;
    }
    if (result != SendResult::kSent) {
      ++counters_.send_failed;
      return result;
    }
  }
  ++sent;
  return SendResult::kSent;
}

SendResult EscLink::sendRawCommand(
    const std::array<std::int16_t, kMotorCount>& per_motor) noexcept {
  dronecan::RawCommand message;
  for (std::size_t motor = 0; motor < kMotorCount; ++motor) {
    const std::size_t slot = config_.esc_index[motor];
    if (slot >= dronecan::RawCommand::kMaxCommands) {
      continue;  // no such slot: that motor cannot be commanded (the config loader forbids it)
    }
    message.cmd[slot] = per_motor[motor];
    message.count = std::max(message.count, static_cast<std::uint8_t>(slot + 1U));
  }
  return publish(message, config_.raw_command_priority, counters_.raw_commands_sent);
}

SendResult EscLink::sendArmingStatus(bool armed) noexcept {
  const dronecan::ArmingStatus message{.status = armed ? dronecan::ArmingStatus::kStatusFullyArmed
                                                       : dronecan::ArmingStatus::kStatusDisarmed};
  return publish(message, config_.status_priority, counters_.arming_sent);
}

SendResult EscLink::sendNodeStatus(std::uint32_t uptime_s, std::uint8_t health,
                                   std::uint8_t mode) noexcept {
  const dronecan::NodeStatus message{.uptime_sec = uptime_s,
                                     .health = static_cast<dronecan::NodeStatus::Health>(health),
                                     .mode = static_cast<dronecan::NodeStatus::Mode>(mode)};
  return publish(message, config_.status_priority, counters_.node_status_sent);
}

void EscLink::poll(std::int64_t now_ns) noexcept {
  CanFrame frame;
  std::size_t taken = 0;
  while (taken < config_.max_frames_per_poll && transport_.receive(frame)) {
    accept(frame, now_ns);
    ++taken;
  }
  if (taken == config_.max_frames_per_poll) {
    ++counters_.poll_limit_hits;
  }
  rx_.expire(now_ns);
  counters_.rx = rx_.stats();
}

void EscLink::accept(const CanFrame& frame, std::int64_t now_ns) noexcept {
  const std::optional<dronecan::MessageFrameId> id = dronecan::parseMessageFrameId(frame.id);
  if (id && id->source_node_id == config_.own_node_id) {
    ++counters_.own_node_id_frames;
  }
  const dronecan::RxResult result = rx_.accept(frame);
  if (result.outcome != dronecan::RxOutcome::kTransferComplete) {
    return;
  }
  const dronecan::Transfer& transfer = result.transfer;
  const std::int64_t time_ns = receiveTime(transfer.timestamp_ns, now_ns);
  if (const auto status = dronecan::decodeAs<dronecan::EscStatus>(transfer)) {
    onEscStatus(*status, transfer, time_ns);
  } else if (const auto heartbeat = dronecan::decodeAs<dronecan::NodeStatus>(transfer)) {
    onNodeStatus(*heartbeat, transfer.source_node_id, time_ns);
  } else if (transfer.data_type_id == dronecan::RawCommand::kDataTypeId) {
    // Decoding is not needed: that someone commands the ESCs is the whole news.
    ++counters_.foreign_raw_commands;
    onForeignMaster(transfer.source_node_id, time_ns);
  } else if (transfer.data_type_id == dronecan::ArmingStatus::kDataTypeId) {
    // Armed or not, whoever broadcasts it believes it is the ESCs' master.
    ++counters_.foreign_arming_status;
    onForeignMaster(transfer.source_node_id, time_ns);
  }
}

void EscLink::onForeignMaster(std::uint8_t source, std::int64_t time_ns) noexcept {
  last_foreign_master_ns_ = time_ns;
  last_foreign_master_node_ = source;
}

void EscLink::onEscStatus(const dronecan::EscStatus& status, const dronecan::Transfer& transfer,
                          std::int64_t time_ns) noexcept {
  // The ESC is known by its node id; its esc_index is checked, not trusted, so that two ESCs
  // configured with the same slot cannot overwrite each other's report.
  const std::size_t motor = motorOf(transfer.source_node_id);
  if (motor == kMotorCount) {
    ++counters_.unknown_node_frames;
    return;
  }
  if (status.esc_index != config_.esc_index[motor]) {
    ++counters_.esc_index_mismatches;
  }
  EscReport& report = reports_[motor];
  report.status_seen = true;
  report.status_time_ns = time_ns;
  report.error_count = status.error_count;
  report.voltage_v = status.voltage_v;
  report.current_a = status.current_a;
  report.temperature_k = status.temperature_k;
  report.rpm = status.rpm;
  report.power_rating_pct = status.power_rating_pct;
  report.esc_index = status.esc_index;
  ++report.status_count;
  if (reboot_checks_[motor].onEscStatus(transfer.transfer_id, time_ns)) {
    ++report.reboots;
  }
}

void EscLink::onNodeStatus(const dronecan::NodeStatus& status, std::uint8_t source,
                           std::int64_t time_ns) noexcept {
  const std::size_t motor = motorOf(source);
  if (motor == kMotorCount) {
    ++counters_.other_node_status;
    return;
  }
  EscReport& report = reports_[motor];
  // Uptime only grows while a node runs; going backwards means it restarted (and an AM32 ESC
  // then needs a zero command again before it spins), once something else agrees.
  if (reboot_checks_[motor].onNodeStatus(status.uptime_sec, time_ns)) {
    ++report.reboots;
  }
  report.node_status_seen = true;
  report.node_status_time_ns = time_ns;
  report.uptime_s = status.uptime_sec;
  report.health = static_cast<std::uint8_t>(status.health);
  report.mode = static_cast<std::uint8_t>(status.mode);
  ++report.node_status_count;
}

const EscReport& EscLink::report(std::size_t motor) const noexcept {
  return motor < kMotorCount ? reports_[motor] : kNoReport;
}

bool EscLink::stale(std::size_t motor, std::int64_t now_ns) const noexcept {
  const EscReport& r = report(motor);
  return !r.status_seen || now_ns - r.status_time_ns > config_.status_timeout_ns;
}

std::size_t EscLink::motorOf(std::uint8_t node_id) const noexcept {
  const auto it = std::find(config_.node_ids.begin(), config_.node_ids.end(), node_id);
  return static_cast<std::size_t>(it - config_.node_ids.begin());
}

}  // namespace qrecover::can
