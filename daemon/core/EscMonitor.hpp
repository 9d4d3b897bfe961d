#pragma once
// What the loop learns each cycle from the ESC link's reports, turned into edges: an ESC going
// stale or fresh, an ESC that rebooted, an ESC whose error count rose, a foreign master starting an
// episode. Each edge is
// published once as an event; the levels (stale mask, foreign master recent) feed the vehicle
// state machine's guards.
#include <array>
#include <cstdint>

#include "can/esc/EscLink.hpp"
#include "daemon/core/Ports.hpp"

namespace qrecover::daemon {

struct EscObservation {
  std::uint8_t stale_mask = 0;     ///< bit i: motor i+1 stale
  std::uint8_t rebooted_mask = 0;  ///< bit i: motor i+1 rebooted since the last cycle
  /// bit i: motor i+1's error count rose within the error hold-off (AM32 counts failed starts,
  /// desyncs and overcurrent events; a rising count is an ESC in trouble, not a lost line).
  std::uint8_t error_mask = 0;
  bool foreign_master_recent = false;
  /// Another master's RawCommand or ArmingStatus has been heard since start, the latest at
  /// last_foreign_master_ns [ns] (what the loop's listen-before-talk window counts from).
  bool foreign_master_heard = false;
  std::int64_t last_foreign_master_ns = 0;
  std::array<std::int32_t, can::kMotorCount> rpm{};  ///< last reported [rev/min]
};

class EscMonitor {
 public:
  /// A foreign RawCommand or ArmingStatus makes the foreign master "recent" for
  /// `foreign_master_holdoff_ns`; an episode ends when that long passes without one. An ESC whose
  /// error count rose stays in error_mask for `error_holdoff_ns`; its kEscErrors event repeats at
  /// most once per hold-off while the count keeps rising.
  EscMonitor(std::int64_t foreign_master_holdoff_ns, std::int64_t error_holdoff_ns) noexcept;

  /// Reads the link's reports after its poll(now_ns); publishes the edges to `sink`.
  const EscObservation& observe(const can::EscLink& esc, std::int64_t now_ns,
                                OutputSink& sink) noexcept;

  [[nodiscard]] const EscObservation& last() const noexcept { return observation_; }

 private:
  /// Tracks motor's error count; true when a kEscErrors event is due.
  bool errorEventDue(std::size_t motor, const can::EscReport& report, std::int64_t now_ns) noexcept;

  std::int64_t foreign_master_holdoff_ns_;
  // Every ESC starts stale without an event: not having heard one yet is not news, its first
  // esc.Status (kEscFresh) is.
  std::uint8_t stale_mask_ = (1U << can::kMotorCount) - 1U;
  std::array<std::uint32_t, can::kMotorCount> reboots_{};
  std::int64_t error_holdoff_ns_;
  std::array<std::uint32_t, can::kMotorCount> error_counts_{};
  std::array<std::uint64_t, can::kMotorCount> error_statuses_{};  ///< the status they came with
  std::array<std::int64_t, can::kMotorCount> last_error_rise_ns_{};
  std::array<std::int64_t, can::kMotorCount> last_error_event_ns_{};
  std::uint8_t error_mask_ = 0;
  std::uint64_t foreign_master_transfers_ = 0;
  std::int64_t last_foreign_ns_ = 0;
  bool foreign_episode_ = false;
  EscObservation observation_{};
};

}  // namespace qrecover::daemon
