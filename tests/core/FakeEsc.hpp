#pragma once
// A stand-in for one AM32 DroneCAN ESC node, enough to drive the loop core deterministically:
// it publishes esc.Status at 25 Hz and NodeStatus at 1 Hz (uptime since its last boot), and
// follows AM32's arming rule: it spins only after ArmingStatus 255 followed by a zero
// RawCommand, and forgets both when it reboots. Allocation-free, so the allocation test uses it.
#include <array>
#include <cstdint>
#include <span>

#include "can/CanTransport.hpp"
#include "can/dronecan/FrameId.hpp"
#include "can/dronecan/MessageCodec.hpp"
#include "can/dronecan/TransferId.hpp"

namespace qrecover::daemon::test {

inline constexpr std::int64_t kMs = 1'000'000;
inline constexpr std::int64_t kS = 1'000'000'000;

class FakeEsc {
 public:
  static constexpr std::int64_t kStatusPeriodNs = 40 * kMs;  // AM32: 25 Hz
  static constexpr std::int64_t kNodeStatusPeriodNs = kS;
  static constexpr std::uint8_t kPriority = 24;  // AM32's esc.Status and NodeStatus

  FakeEsc(can::CanTransport& port, std::uint8_t node_id, std::uint8_t esc_index,
          std::uint8_t master_node_id, std::int64_t boot_ns) noexcept
      : port_(port),
        node_id_(node_id),
        esc_index_(esc_index),
        master_node_id_(master_node_id),
        boot_ns_(boot_ns),
        next_status_ns_(boot_ns),
        next_node_status_ns_(boot_ns) {}

  /// Reads what the bus brought, then publishes what is due at `now_ns`.
  void step(std::int64_t now_ns) noexcept {
    can::CanFrame frame;
    while (port_.receive(frame)) {
      onFrame(frame);
    }
    if (silent_) {
      return;
    }
    if (now_ns >= next_status_ns_) {
      next_status_ns_ += kStatusPeriodNs;
      dronecan::EscStatus status;
      status.voltage_v = 16.0F;
      status.current_a = 0.5F;
      status.temperature_k = 300.0F;
      status.rpm = spinning() ? 1000 + command_ : 0;
      status.esc_index = esc_index_;
      status.error_count = error_count_;
      publish(status);
    }
    if (now_ns >= next_node_status_ns_) {
      next_node_status_ns_ += kNodeStatusPeriodNs;
      dronecan::NodeStatus heartbeat;
      heartbeat.uptime_sec = static_cast<std::uint32_t>((now_ns - boot_ns_) / kS);
      publish(heartbeat);
    }
  }

  /// Counts `count` more errors (failed starts, desyncs), reported from the next esc.Status on.
  void addErrors(std::uint32_t count) noexcept { error_count_ += count; }

  /// Stops (true) or resumes (false) everything it publishes, as a cut wire would.
  void setSilent(bool silent) noexcept { silent_ = silent; }

  /// Restarts at `now_ns`: uptime from 0, disarmed, transfer ids from 0, and its first esc.Status
  /// and NodeStatus right away, as AM32 after start-up (which is how the master learns of the
  /// reboot: the uptime went backwards and the esc.Status transfer ids restarted).
  void reboot(std::int64_t now_ns) noexcept {
    boot_ns_ = now_ns;
    next_status_ns_ = now_ns;
    next_node_status_ns_ = now_ns;
    transfer_ids_ = dronecan::TransferIdCounters{};
    armed_ = false;
    zero_seen_ = false;
    error_count_ = 0;  // AM32 counts from its boot
  }

  [[nodiscard]] bool armed() const noexcept { return armed_; }
  [[nodiscard]] bool spinning() const noexcept { return armed_ && zero_seen_ && command_ > 0; }
  [[nodiscard]] std::int16_t command() const noexcept { return command_; }
  [[nodiscard]] std::uint64_t rawCommands() const noexcept { return raw_commands_; }
  /// RawCommands above zero this ESC ignored because it had not yet seen its zero after arming.
  [[nodiscard]] std::uint64_t ignoredCommands() const noexcept { return ignored_; }
  [[nodiscard]] std::uint64_t zerosWhileArmed() const noexcept { return zeros_while_armed_; }

 private:
  template <typename T>
  void publish(const T& message) noexcept {
    const std::optional<std::uint8_t> tid = transfer_ids_.next(T::kDataTypeId);
    std::array<can::CanFrame, dronecan::kMaxFramesOf<T>> frames{};
    const std::size_t count = dronecan::encodeFrames(message, kPriority, node_id_, *tid, frames);
    for (std::size_t i = 0; i < count; ++i) {
      (void)port_.send(frames[i]);
    }
  }

  void onFrame(const can::CanFrame& frame) noexcept {
    const auto id = dronecan::parseMessageFrameId(frame.id);
    // The master's messages are all single frames: the payload is the data less the tail byte.
    if (!id || id->source_node_id != master_node_id_ || frame.dlc == 0) {
      return;
    }
    const auto payload = std::span<const std::uint8_t>(frame.data).first(frame.dlc - 1U);
    if (id->data_type_id == dronecan::RawCommand::kDataTypeId) {
      const auto raw = dronecan::RawCommand::decode(payload);
      if (!raw || raw->count <= esc_index_) {
        return;
      }
      ++raw_commands_;
      command_ = raw->cmd[esc_index_];
      if (armed_ && command_ == 0) {
        zero_seen_ = true;
        ++zeros_while_armed_;
      } else if (armed_ && !zero_seen_ && command_ > 0) {
        ++ignored_;
      }
    } else if (id->data_type_id == dronecan::ArmingStatus::kDataTypeId) {
      const auto arming = dronecan::ArmingStatus::decode(payload);
      if (!arming) {
        return;
      }
      const bool armed = arming->status == dronecan::ArmingStatus::kStatusFullyArmed;
      if (!armed) {
        zero_seen_ = false;
      }
      armed_ = armed;
    }
  }

  can::CanTransport& port_;
  std::uint8_t node_id_;
  std::uint8_t esc_index_;
  std::uint8_t master_node_id_;
  std::int64_t boot_ns_;
  std::int64_t next_status_ns_;
  std::int64_t next_node_status_ns_;
  dronecan::TransferIdCounters transfer_ids_;
  bool silent_ = false;
  std::uint32_t error_count_ = 0;
  bool armed_ = false;
  bool zero_seen_ = false;
  std::int16_t command_ = 0;
  std::uint64_t raw_commands_ = 0;
  std::uint64_t ignored_ = 0;
  std::uint64_t zeros_while_armed_ = 0;
};

}  // namespace qrecover::daemon::test
