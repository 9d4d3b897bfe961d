#pragma once
// The loop core's ports fed from a recording, so that qrecover-replay runs the very LoopCore the
// daemon runs:
//   ReplayImu      an ImuSource: the recorded raw FIFO samples rebuilt as the driver's samples
//                  (spi::icm42688SampleFromRaw) and the driver's state, through the real
//                  ImuSampleStage (mounting, gyro bias at rest, estimator, collision detector);
//   ReplayEscBus   a CanTransport: what the ESC link knew of each ESC (EscFeedback) sent again as
//                  esc.Status (and NodeStatus for reboots, RawCommand for a foreign master) with
//                  the recorded receive times, so the real EscLink and EscMonitor see the same
//                  reports, staleness and edges; what the core sends is taken and counted.
// The commands go into the core's own ring, the shell's counters through setShellCounters.
#include <array>
#include <cstdint>
#include <deque>

#include "can/CanTransport.hpp"
#include "can/dronecan/TransferId.hpp"
#include "can/esc/EscLink.hpp"
#include "daemon/core/ImuSampleStage.hpp"
#include "records/Records.hpp"

namespace qrecover::replay {

class ReplayImu final : public daemon::ImuSource {
 public:
  explicit ReplayImu(const daemon::ImuStageConfig& config) noexcept : stage_(config) {}

  /// The inputs of the cycle `record` was recorded in; update() then replays them.
  void load(const daemon::CycleRecord& record) noexcept;

  void update(std::int64_t now_ns, daemon::OutputSink& sink) noexcept override;
  void setFlightContext(double expected_thrust_n, bool accelerometer_untrusted) noexcept override {
    stage_.setFlightContext(expected_thrust_n, accelerometer_untrusted);
  }
  [[nodiscard]] const daemon::ImuView& view() const noexcept override { return stage_.view(); }
  /// For a recording that does not start at the daemon's start: the estimate to start from.
  void seed(const Eigen::Quaterniond& attitude, const Eigen::Vector3d& bias_rad_s) noexcept {
    stage_.seed(attitude, bias_rad_s);
  }

 private:
  daemon::ImuSampleStage stage_;
  std::array<spi::Icm42688Sample, daemon::kRecordedImuSamples> samples_{};
  std::size_t count_ = 0;
  daemon::ImuDriverReport driver_{};
};

class ReplayEscBus final : public can::CanTransport {
 public:
  /// The node ids and slots the frames must carry: the ESC link's configuration.
  explicit ReplayEscBus(const can::EscLinkConfig& config) noexcept;

  /// Queues the frames that give the ESC link, at its next poll, what it knew in `record`'s cycle.
  void load(const daemon::CycleRecord& record);

  can::SendResult send(const can::CanFrame& frame) noexcept override;
  bool receive(can::CanFrame& frame) noexcept override;
  [[nodiscard]] const can::TransportCounters& counters() const noexcept override {
    return counters_;
  }

 private:
  template <class Message>
  void queue(const Message& message, std::uint8_t node_id, dronecan::TransferIdCounters& ids,
             std::int64_t time_ns);
  /// The esc.Status motor's ESC sent at time_ns, as `record` has it.
  void queueStatus(std::size_t motor, const daemon::CycleRecord& record, std::int64_t time_ns);
  /// A reboot of motor's ESC as the ESC link recognises one (RebootCorroboration.hpp).
  void queueReboot(std::size_t motor, const daemon::CycleRecord& record);
  void restartTransferIds(std::size_t motor) noexcept;

  can::EscLinkConfig config_;
  std::uint8_t foreign_node_id_;
  std::deque<can::CanFrame> rx_;
  bool started_ = false;
  std::array<std::int64_t, can::kMotorCount> status_time_ns_{};
  std::array<bool, can::kMotorCount> status_sent_{};
  std::array<std::uint32_t, can::kMotorCount> reboots_{};
  std::uint32_t foreign_raw_commands_ = 0;
  std::array<dronecan::TransferIdCounters, can::kMotorCount> motor_ids_{};
  std::array<std::uint64_t, can::kMotorCount> statuses_since_boot_{};  // esc.Status queued
  dronecan::TransferIdCounters foreign_ids_{};
  can::TransportCounters counters_{};
};

}  // namespace qrecover::replay
