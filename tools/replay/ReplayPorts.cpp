#include "tools/replay/ReplayPorts.hpp"

#include <algorithm>

#include "can/dronecan/MessageCodec.hpp"
#include "spi/icm42688/Icm42688Driver.hpp"

namespace qrecover::replay {
namespace {

// NodeStatus uptime of the replayed ESCs at the start: they booted long ago. A recorded reboot
// is replayed as the ESC link saw one: its esc.Status transfer ids restart at 0 and a NodeStatus
// with uptime 0 follows (RebootCorroboration.hpp).
constexpr std::uint32_t kReplayUptimeS = 1'000'000;

}  // namespace

void ReplayImu::load(const daemon::CycleRecord& record) noexcept {
  count_ = std::min<std::size_t>(record.imu_samples, samples_.size());
  for (std::size_t i = 0; i < count_; ++i) {
    const daemon::RawImuSample& raw = record.imu_raw[i];
    samples_[i] =
        spi::icm42688SampleFromRaw(record.time_ns + raw.time_offset_ns, raw.accel, raw.gyro);
  }
  // The driver's per-kind counters are not recorded, only the sums the record shows: enough for
  // the view (imu_errors, imu_fifo_overflows); the replayed imu_fault events differ in kind.
  driver_ = daemon::ImuDriverReport{.running = record.imu_driver_running,
                                    .samples_lost = record.imu_samples_lost};
  driver_.fault_counts[0] = record.imu_errors;
  driver_.fault_counts[3] = record.imu_fifo_overflows;
}

void ReplayImu::update(std::int64_t now_ns, daemon::OutputSink& sink) noexcept {
  stage_.process(now_ns, std::span<const spi::Icm42688Sample>(samples_.data(), count_), driver_,
                 sink);
}

ReplayEscBus::ReplayEscBus(const can::EscLinkConfig& config) noexcept
    : config_(config), foreign_node_id_(125) {
  // Another master's node id: none of ours.
  while (foreign_node_id_ == config_.own_node_id ||
         std::find(config_.node_ids.begin(), config_.node_ids.end(), foreign_node_id_) !=
             config_.node_ids.end()) {
    --foreign_node_id_;
  }
}

template <class Message>
void ReplayEscBus::queue(const Message& message, std::uint8_t node_id,
                         dronecan::TransferIdCounters& ids, std::int64_t time_ns) {
  std::array<can::CanFrame, dronecan::kMaxFramesOf<Message>> frames{};
  const std::optional<std::uint8_t> transfer_id = ids.next(Message::kDataTypeId);
  const std::size_t count =
      transfer_id ? dronecan::encodeFrames(message, 24, node_id, *transfer_id, frames) : 0;
  for (std::size_t i = 0; i < count; ++i) {
    frames[i].timestamp_ns = time_ns;
    rx_.push_back(frames[i]);
  }
}

void ReplayEscBus::load(const daemon::CycleRecord& record) {
  using daemon::EscFeedback;
  for (std::size_t motor = 0; motor < can::kMotorCount; ++motor) {
    const EscFeedback& esc = record.esc[motor];
    if (!started_) {
      // The baseline uptime; the reboots the recording starts with are history.
      queue(dronecan::NodeStatus{.uptime_sec = kReplayUptimeS}, config_.node_ids[motor],
            motor_ids_[motor], record.time_ns);
      reboots_[motor] = esc.reboots;
    }
    while (reboots_[motor] < esc.reboots) {
      ++reboots_[motor];
      queueReboot(motor, record);
    }
    if (esc.status_offset_ns == EscFeedback::kStatusNever ||
        (esc.status_offset_ns == EscFeedback::kStatusTooOld && status_sent_[motor])) {
      continue;
    }
    const std::int64_t time_ns = record.time_ns + esc.status_offset_ns;
    if (status_sent_[motor] && time_ns == status_time_ns_[motor]) {
      continue;  // no new esc.Status in this cycle
    }
    queueStatus(motor, record, time_ns);
  }
  if (!started_) {
    foreign_raw_commands_ = record.foreign_raw_commands;
  }
  if (record.foreign_raw_commands > foreign_raw_commands_) {
    foreign_raw_commands_ = record.foreign_raw_commands;
    dronecan::RawCommand command;
    command.count = static_cast<std::uint8_t>(can::kMotorCount);
    queue(command, foreign_node_id_, foreign_ids_,
          record.time_ns + record.foreign_raw_command_offset_ns);
  }
  started_ = true;
}

void ReplayEscBus::queueStatus(std::size_t motor, const daemon::CycleRecord& record,
                               std::int64_t time_ns) {
  const daemon::EscFeedback& esc = record.esc[motor];
  queue(dronecan::EscStatus{.error_count = esc.error_count,
                            .voltage_v = esc.voltage_v,
                            .rpm = record.esc_rpm[motor],
                            .esc_index = config_.esc_index[motor]},
        config_.node_ids[motor], motor_ids_[motor], time_ns);
  ++statuses_since_boot_[motor];
  status_sent_[motor] = true;
  status_time_ns_[motor] = time_ns;
}

void ReplayEscBus::restartTransferIds(std::size_t motor) noexcept {
  motor_ids_[motor] = dronecan::TransferIdCounters{};
  statuses_since_boot_[motor] = 0;
}

void ReplayEscBus::queueReboot(std::size_t motor, const daemon::CycleRecord& record) {
  const daemon::EscFeedback& esc = record.esc[motor];
  const std::int64_t status_ns = esc.status_offset_ns > daemon::EscFeedback::kStatusTooOld
                                     ? record.time_ns + esc.status_offset_ns
                                     : record.time_ns;
  // A restart is a transfer id 0 that does not follow 31; after a 31 the first 0 is in sequence,
  // so a second one is needed (the same report twice changes nothing the link reports).
  const bool last_was_31 = statuses_since_boot_[motor] > 0 &&
                           statuses_since_boot_[motor] % dronecan::kTransferIdCount == 0;
  restartTransferIds(motor);
  if (last_was_31) {
    queueStatus(motor, record, status_ns);
    restartTransferIds(motor);
  }
  queueStatus(motor, record, status_ns);
  queue(dronecan::NodeStatus{.uptime_sec = 0}, config_.node_ids[motor], motor_ids_[motor],
        record.time_ns);
}

can::SendResult ReplayEscBus::send(const can::CanFrame& /*frame*/) noexcept {
  ++counters_.frames_sent;
  return can::SendResult::kSent;
}

bool ReplayEscBus::receive(can::CanFrame& frame) noexcept {
  if (rx_.empty()) {
    return false;
  }
  frame = rx_.front();
  rx_.pop_front();
  ++counters_.frames_received;
  return true;
}

}  // namespace qrecover::replay
