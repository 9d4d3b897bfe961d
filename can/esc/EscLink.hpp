#pragma once
// The daemon's side of the DroneCAN ESC protocol (the bus master), over any CanTransport: it
// publishes esc.RawCommand, safety.ArmingStatus and its own NodeStatus, and keeps what the ESCs
// report of themselves (esc.Status, NodeStatus). It also watches for a second master: any
// RawCommand or ArmingStatus it hears was sent by someone else. Its reassembler keeps a session
// for each configured ESC, so that start frames from other (or spoofed) node ids cannot starve
// their esc.Status; a reboot is counted only when corroborated (RebootCorroboration.hpp).
//
// Real-time safe: no allocation, no system calls beyond the transport's, no clock reads; time is
// passed in [ns, CLOCK_MONOTONIC, the clock of the transport's receive stamps].
#include <array>
#include <cstddef>
#include <cstdint>

#include "can/CanTransport.hpp"
#include "can/dronecan/MessageCodec.hpp"
#include "can/dronecan/Reassembler.hpp"
#include "can/dronecan/TransferId.hpp"
#include "can/esc/RebootCorroboration.hpp"

namespace qrecover::can {

inline constexpr std::size_t kMotorCount = 4;

struct EscLinkConfig {
  /// The daemon's own node id [1, 127] (1..125 for a device).
  std::uint8_t own_node_id = 10;
  /// Node id of the ESC of motor 1..4 (index 0 is motor 1).
  std::array<std::uint8_t, kMotorCount> node_ids{20, 21, 22, 23};
  /// RawCommand slot of motor 1..4 [0, 19]; a permutation of 0..3 keeps RawCommand one frame.
  std::array<std::uint8_t, kMotorCount> esc_index{0, 1, 2, 3};
  /// DroneCAN priority of RawCommand [0, 31], 0 highest (PX4 uses 0).
  std::uint8_t raw_command_priority = 0;
  /// DroneCAN priority of ArmingStatus and NodeStatus [0, 31].
  std::uint8_t status_priority = 16;
  /// An esc.Status older than this makes its ESC stale [ns].
  std::int64_t status_timeout_ns = 100'000'000;
  /// At most this many frames are taken per poll(), so that a flooded bus cannot hold the loop;
  /// the rest wait for the next cycle (the transport queues them) [frames].
  std::size_t max_frames_per_poll = 64;
};

/// What we know of one ESC (motor i).
struct EscReport {
  bool status_seen = false;         ///< an esc.Status has arrived since start
  std::int64_t status_time_ns = 0;  ///< receive time of the latest esc.Status [ns]
  std::uint32_t error_count = 0;
  float voltage_v = 0.0F;             ///< [V]
  float current_a = 0.0F;             ///< [A]
  float temperature_k = 0.0F;         ///< [K]
  std::int32_t rpm = 0;               ///< [rev/min]
  std::uint8_t power_rating_pct = 0;  ///< [%]
  std::uint8_t esc_index = 0;  ///< the slot the ESC says it listens to (should match the config)
  std::uint64_t status_count = 0;  ///< esc.Status messages received
  bool node_status_seen = false;
  std::int64_t node_status_time_ns = 0;  ///< receive time of the latest NodeStatus [ns]
  std::uint32_t uptime_s = 0;            ///< [s]
  std::uint8_t health = 0, mode = 0;     ///< NodeStatus health [0, 3] and mode [0, 7]
  std::uint64_t node_status_count = 0;   ///< NodeStatus messages received
  /// Corroborated restarts: the NodeStatus uptime went backwards and the esc.Status stream or
  /// the next NodeStatus agreed (RebootCorroboration.hpp).
  std::uint32_t reboots = 0;
};

struct EscLinkCounters {
  std::uint64_t raw_commands_sent = 0;  ///< transfers the transport took (all frames sent)
  std::uint64_t arming_sent = 0;
  std::uint64_t node_status_sent = 0;
  std::uint64_t send_dropped = 0;  ///< transfers the transport dropped (queue full)
  std::uint64_t send_failed = 0;   ///< transfers that failed otherwise (link down, error)
  /// RawCommand transfers heard: a second master on the bus. The transport never hands us our
  /// own frames, so one bearing our own node id is another master with a clashing id: counted.
  std::uint64_t foreign_raw_commands = 0;
  /// ArmingStatus transfers heard: another master, armed or not (ours never come back either).
  std::uint64_t foreign_arming_status = 0;
  /// esc.Status transfers from a node id that is none of node_ids.
  std::uint64_t unknown_node_frames = 0;
  /// Frames bearing our own node id: the transport never hands us our own frames, so another
  /// node uses our id (a node id clash, e.g. a second daemon).
  std::uint64_t own_node_id_frames = 0;
  /// esc.Status whose esc_index is not the slot the config gives that ESC's motor (miswired).
  std::uint64_t esc_index_mismatches = 0;
  /// NodeStatus transfers from nodes other than the ESCs (other devices, other masters).
  std::uint64_t other_node_status = 0;
  /// poll() calls that stopped at max_frames_per_poll with frames possibly left.
  std::uint64_t poll_limit_hits = 0;
  dronecan::RxStats rx;  ///< the reassembler's frame outcomes, as of the last poll()
};

/// The reassembler an EscLink with `config` receives with: the types it registers and the
/// sessions it reserves for the ESCs (public for the fuzz target, which mirrors it).
dronecan::Reassembler makeEscLinkReassembler(const EscLinkConfig& config) noexcept;

class EscLink {
 public:
  EscLink(CanTransport& transport, const EscLinkConfig& config) noexcept;

  /// Publishes one RawCommand: per_motor[i] (int14, saturated) goes into slot esc_index[i]; the
  /// array is as long as the highest slot + 1 (4 for a permutation of 0..3: one frame).
  SendResult sendRawCommand(const std::array<std::int16_t, kMotorCount>& per_motor) noexcept;
  /// Publishes ArmingStatus: 255 (fully armed) or 0 (disarmed).
  SendResult sendArmingStatus(bool armed) noexcept;
  /// Publishes our NodeStatus heartbeat; health [0, 3] and mode [0, 7] as in the DSDL.
  SendResult sendNodeStatus(std::uint32_t uptime_s, std::uint8_t health,
                            std::uint8_t mode) noexcept;

  /// Takes the received frames (up to max_frames_per_poll), updates the reports, and drops
  /// partial transfers that timed out.
  void poll(std::int64_t now_ns) noexcept;

  /// The report of motor [0, 3]; an empty report for any other index.
  const EscReport& report(std::size_t motor) const noexcept;
  /// No esc.Status yet, or the latest is older than status_timeout_ns (any index beyond 3 too).
  bool stale(std::size_t motor, std::int64_t now_ns) const noexcept;
  /// RawCommand and ArmingStatus transfers heard from other nodes: another master's traffic.
  std::uint64_t foreignMasterTransfers() const noexcept {
    return counters_.foreign_raw_commands + counters_.foreign_arming_status;
  }
  /// Receive time of the latest of them [ns]; 0 if never.
  std::int64_t lastForeignMasterNs() const noexcept { return last_foreign_master_ns_; }
  /// Source node id of that transfer; 0 if never.
  std::uint8_t lastForeignMasterNode() const noexcept { return last_foreign_master_node_; }
  const EscLinkCounters& counters() const noexcept { return counters_; }
  /// The transport's own counts: error frames, frames it dropped, the link's losses and reopens.
  const TransportCounters& transportCounters() const noexcept { return transport_.counters(); }
  const EscLinkConfig& config() const noexcept { return config_; }

 private:
  template <dronecan::DroneCanMessage T>
  SendResult publish(const T& message, std::uint8_t priority, std::uint64_t& sent) noexcept;
  void accept(const CanFrame& frame, std::int64_t now_ns) noexcept;
  void onEscStatus(const dronecan::EscStatus& status, const dronecan::Transfer& transfer,
                   std::int64_t time_ns) noexcept;
  void onNodeStatus(const dronecan::NodeStatus& status, std::uint8_t source,
                    std::int64_t time_ns) noexcept;
  void onForeignMaster(std::uint8_t source, std::int64_t time_ns) noexcept;
  /// The motor whose ESC has `node_id`, or kMotorCount.
  std::size_t motorOf(std::uint8_t node_id) const noexcept;

  CanTransport& transport_;
  EscLinkConfig config_;
  dronecan::Reassembler rx_;
  dronecan::TransferIdCounters transfer_ids_;
  std::array<EscReport, kMotorCount> reports_{};
  std::array<RebootCorroboration, kMotorCount> reboot_checks_{};
  std::int64_t last_foreign_master_ns_ = 0;
  std::uint8_t last_foreign_master_node_ = 0;
  EscLinkCounters counters_{};
};

}  // namespace qrecover::can
